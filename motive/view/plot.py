"""Plots of a movement over time (matplotlib, Agg backend: no display needed).

:func:`plot_movement` draws three panels sharing the time axis:

1. the angle of every moved joint away from its rest orientation (degrees,
   the geodesic angle of the joint's local orientation, in ``[0, 180]``),
2. the height (``y``, metres) of the wrists and hands (any joint whose name
   says ``wrist`` or ``hand``; the limb tips otherwise),
3. the schedule: one bar per simple movement on its joint's row, from
   :func:`motive.kinematics.schedule`.

The simple movements are also shaded as spans in the first two panels, in
their joint's colour (up to :data:`MAX_SHADED` of them).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from ..kinematics import Trajectory, schedule
from ..rotation import angle_between, identity

__all__ = ["plot_movement", "movement_figure", "line_styles", "height_joints", "MAX_SHADED"]

#: Above this many simple movements (a fitted capture) the angle and height
#: panels are not shaded; the schedule panel still shows every one.
MAX_SHADED = 60


def height_joints(body: Any) -> list[str]:
    """Joints whose heights are plotted: wrists and hands, else the limb tips."""
    names = [j for j in body.joints if "wrist" in j.lower() or "hand" in j.lower()]
    if names:
        return names
    return [j for j in body.joints if not body.children(j)]


def line_styles(n: int) -> list[tuple[tuple[float, float, float, float], str]]:
    """``n`` distinct (RGBA colour, line style) pairs, for ``n`` lines in one legend.

    Up to 10: matplotlib's ``tab10``; up to 20: ``tab20`` (its ten strong
    shades, then their light pairs); more: ``n``
    colours spread over the ``turbo`` colour map. Every colour differs;
    past 10 the line style also cycles (solid, dashed, dotted, dash-dot),
    so neighbours in the legend differ in two ways.
    """
    from matplotlib import colormaps  # noqa: PLC0415

    if n <= 10:
        colours = [colormaps["tab10"](k) for k in range(n)]
    elif n <= 20:
        colours = [colormaps["tab20"](k) for k in [*range(0, 20, 2), *range(1, 20, 2)][:n]]  # the strong shades first
    else:
        colours = [colormaps["turbo"](x) for x in np.linspace(0.03, 0.97, n)]
    dashes = ["-", "--", ":", "-."]
    return [(tuple(float(c) for c in colour), "-" if n <= 10 else dashes[k % 4]) for k, colour in enumerate(colours)]


#: Legend entries per column beside a panel; more lines make more columns.
LEGEND_ROWS = 12


def _legend_outside(ax: Any, n: int) -> Any:
    """The legend of ``ax`` to the right of its axes, off the data (``n`` entries)."""
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8,
                     ncol=max(1, -(-n // LEGEND_ROWS)), frameon=False)


def movement_figure(trajectory: Trajectory, *, size: tuple[float, float] = (10.0, 7.5), title: str | None = None) -> Any:
    """The matplotlib ``Figure`` :func:`plot_movement` writes (Agg backend; close it with ``matplotlib.pyplot.close``).

    Every line of a panel has its own colour (:func:`line_styles`), and the
    legends stand to the right of the panels, clear of the data.
    """
    try:
        import matplotlib  # noqa: PLC0415
    except ImportError:
        raise ImportError("plotting needs matplotlib, motive's plot extra: pip install 'motive[plot]' "
                          "(or pip install matplotlib)") from None
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt  # noqa: PLC0415

    mv = trajectory.movement
    steps = schedule(mv)
    moved = list(dict.fromkeys(s.joint for s in steps))
    t = trajectory.times
    styles = dict(zip(moved, line_styles(len(moved))))
    colours = {j: c for j, (c, _) in styles.items()}
    fig, (ax_a, ax_h, ax_s) = plt.subplots(3, 1, figsize=size, sharex=True, layout="constrained",
                                           gridspec_kw={"height_ratios": [3, 3, max(1.2, 0.45 * len(moved))]})
    try:
        for j in moved:
            ang = np.degrees(angle_between(identity((len(t),)), trajectory.local_orientation(j)))
            ax_a.plot(t, ang, color=colours[j], ls=styles[j][1], label=j, lw=1.8)
        ax_a.set_ylabel("joint angle from rest (deg)")
        if moved:
            _legend_outside(ax_a, len(moved))
        tips = height_joints(trajectory.body)
        for j, (colour, _) in zip(tips, line_styles(len(tips))):
            side = "--" if "left" in j.lower() else "-"  # the body's left dashed, as the joints' names say
            ax_h.plot(t, trajectory.position(j)[:, 1], side, lw=1.5, label=j, color=colour)
        ax_h.set_ylabel("height y (m)")
        _legend_outside(ax_h, len(tips))
        for s in steps if len(steps) <= MAX_SHADED else []:  # a capture's hundreds of spans would grey the panels
            for ax in (ax_a, ax_h):
                ax.axvspan(s.start, s.end, color=colours[s.joint], alpha=0.07, lw=0)
        rows = {j: k for k, j in enumerate(moved)}
        for s in steps:
            y = rows[s.joint]
            ax_s.broken_barh([(s.start, s.end - s.start)], (y - 0.38, 0.76), facecolors=colours[s.joint], alpha=0.8,
                             edgecolor="white")
            deg = np.degrees(s.movement.angle)
            if s.end - s.start > 0.04 * max(trajectory.end, 1e-9):
                ax_s.text((s.start + s.end) / 2, y, f"{deg:.0f}°", ha="center", va="center", fontsize=7, color="white")
        ax_s.set_yticks(range(len(moved)), moved, fontsize=8)
        ax_s.set_ylim(-0.6, len(moved) - 0.4)
        ax_s.invert_yaxis()
        ax_s.set_xlabel("time (s)")
        ax_s.set_title("simple movements", fontsize=9, loc="left")
        for ax in (ax_a, ax_h, ax_s):
            ax.grid(True, alpha=0.3)
        ax_s.set_xlim(float(t[0]), float(t[-1]) if len(t) > 1 else float(t[0]) + 1.0)
        fig.suptitle(title or getattr(mv, "name", "") or "movement")
    except BaseException:
        plt.close(fig)
        raise
    return fig


def plot_movement(trajectory: Trajectory, path: str | os.PathLike[str], *, size: tuple[float, float] = (10.0, 7.5),
                  dpi: int = 100, title: str | None = None) -> Path:
    """Write joint angles, hand heights and the movement's schedule over time as an image.

    Parameters
    ----------
    trajectory : Trajectory
        A sampled movement (its ``movement`` gives the schedule).
    path : path
        Output file; the format follows the extension (``.png``, ``.svg``, ``.pdf``).
    size : (float, float)
        Figure size in inches.
    dpi : int
        Pixels per inch for raster output.
    title : str, optional
        Default: the movement's name.

    Returns
    -------
    Path
    """
    fig = movement_figure(trajectory, size=size, title=title)
    import matplotlib.pyplot as plt  # noqa: PLC0415

    out = Path(path)
    try:
        fig.savefig(out, dpi=dpi)
    finally:
        plt.close(fig)
    return out
