"""Seeing movement: a 3-D body in a window or rendered offscreen, and plots.

Only this package imports open3d, and lazily: importing :mod:`motive.view`
costs nothing until something is drawn. When open3d cannot be loaded the
error (:class:`ViewUnavailable`) says in one line how to fix it.

* :mod:`~motive.view.scene` builds the body meshes and poses them,
* :mod:`~motive.view.camera` frames the body and projects points to pixels,
* :mod:`~motive.view.offscreen` renders to arrays, PNG, GIF and MP4,
* :mod:`~motive.view.window` plays clips in a real-time window,
* :mod:`~motive.view.plot` draws joint angles and heights over time (matplotlib).
"""

from __future__ import annotations

from ._o3d import ViewUnavailable, have_display
from .camera import Camera, frame_points
from .scene import BodyMesh, Clip, Scene

__all__ = [
    "ViewUnavailable",
    "have_display",
    "Camera",
    "frame_points",
    "BodyMesh",
    "Clip",
    "Scene",
    "clip_of",
    "render_frames",
    "play",
    "view_side_by_side",
]


def clip_of(trajectory, name: str | None = None) -> Clip:
    """A :class:`Clip` of a trajectory (anything with body, times, orientations, positions)."""
    return Clip.from_trajectory(trajectory, name)


def render_frames(*args, **kwargs):
    """See :func:`motive.view.offscreen.render_frames`."""
    from .offscreen import render_frames as f

    return f(*args, **kwargs)


def play(*args, **kwargs):
    """See :func:`motive.view.window.play`."""
    from .window import play as f

    return f(*args, **kwargs)


def view_side_by_side(*args, **kwargs):
    """See :func:`motive.view.window.view_side_by_side`."""
    from .window import view_side_by_side as f

    return f(*args, **kwargs)
