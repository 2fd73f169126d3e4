"""BVH writer: exact round trip by default, atomic on disk.

By default every float is written exactly, so ``read_bvh(write_bvh(b))``
gives back bit-identical offsets, End Sites, motion values and frame time:
hierarchy numbers with Python's shortest round-trip ``repr``, motion columns
in the fewest fixed decimals (up to 6) that read back to the same float64, or
with ``repr`` when no such form exists. ``precision=n`` writes ``n``
significant digits instead (``'%.{n}g'``), which then is the precision
preserved. Negative zero is written as ``0``, never ``-0``.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import numpy as np

from .._files import write_text_atomic
from .bvh_types import BVH

__all__ = ["format_bvh", "write_bvh"]


def _formatter(precision: int | None) -> Callable[[float], str]:
    if precision is None:
        return float.__repr__
    if not isinstance(precision, int) or isinstance(precision, bool) or not 1 <= precision <= 17:
        raise ValueError(f"precision {precision!r}: expected an int from 1 to 17, or None for exact")
    return f"%.{precision}g".__mod__


#: Deepest indentation written (tabs); joints deeper than this are indented as much.
_MAX_INDENT = 32

#: Decimals tried for the exact fixed-point form of a column (see :func:`_column_formats`).
_MAX_DECIMALS = 6
#: Columns with larger magnitudes are written with ``repr`` (fixed point is exact only below).
_FIXED_LIMIT = 1e9


def _column_formats(motion: np.ndarray, precision: int | None) -> list[str]:
    """One ``%``-format per motion column that writes every value of it exactly.

    For the exact mode (``precision=None``) a column whose values are all the
    float64 nearest to a decimal with ``d <= 6`` places is written as
    ``%.{d}f`` (the smallest such ``d``), which reads back bit-identical:
    ``rint(x * 10**d) / 10**d == x`` means ``x`` is the correctly rounded value
    of that decimal, and for ``|x| < 1e9`` printf's rounding gives that same
    decimal. Other columns use ``%r`` (Python's shortest round-trip repr).
    With a ``precision`` every column is ``%.{precision}g``.
    """
    C = motion.shape[1]
    if precision is not None:
        return [f"%.{precision}g"] * C
    fmts = ["%r"] * C
    todo = np.flatnonzero(np.abs(motion).max(axis=0, initial=0.0) < _FIXED_LIMIT)
    if todo.size == 0:
        return fmts
    # the smallest d on the first rows is a lower bound for the whole column: find it there,
    # then confirm on all rows (one full pass for most columns), raising d where it fails
    start = np.full(C, _MAX_DECIMALS + 1)
    head = motion[:64, todo]
    for d in range(_MAX_DECIMALS, -1, -1):
        s = 10.0**d
        start[todo[(np.rint(head * s) / s == head).all(axis=0)]] = d
    for d in range(_MAX_DECIMALS + 1):
        cols = todo[start[todo] <= d]
        if cols.size == 0:
            continue
        s = 10.0**d
        sub = motion[:, cols]
        exact = (np.rint(sub * s) / s == sub).all(axis=0)
        for c in cols[exact]:
            fmts[int(c)] = f"%.{d}f"
        todo = np.setdiff1d(todo, cols[exact], assume_unique=True)
        if todo.size == 0:
            break
    return fmts


def _motion_text(motion: np.ndarray, precision: int | None) -> str:
    """The MOTION rows of ``motion`` ``(F, C)``, ``F >= 1``, ``C >= 1``.

    One row format for all frames and a single C-level ``%`` over the values
    (no Python loop per frame or value). A column that holds one value in
    every frame (unused fingers, fixed channels) is formatted once and put
    into the row format as text.
    """
    motion = motion + 0.0  # -0.0 + 0.0 is +0.0: no "-0" in the file
    const = (motion == motion[:1]).all(axis=0)
    varies = np.flatnonzero(~const)
    fmts = [""] * motion.shape[1]
    for c, f in zip(np.flatnonzero(const), _column_formats(motion[:1, const], precision)):
        fmts[int(c)] = (f % float(motion[0, c])).replace("%", "%%")
    for c, f in zip(varies, _column_formats(motion[:, varies], precision)):
        fmts[int(c)] = f
    row = " ".join(fmts) + "\n"
    if varies.size == 0:
        return row * motion.shape[0]
    return (row * motion.shape[0]) % tuple(motion[:, varies].ravel().tolist())


def format_bvh(bvh: BVH, *, precision: int | None = None) -> str:
    """BVH text of ``bvh`` (LF line ends, one tab per level, at most 32).

    Parameters
    ----------
    bvh : BVH
    precision : int, optional
        Significant digits for every number; ``None`` (default) writes the
        shortest text that reads back to the same float64. Rounding values
        within ``10**-precision`` of the largest float64 can overflow to a
        value the reader rejects.

    Returns
    -------
    str
    """
    fmt = _formatter(precision)

    def vec(v: np.ndarray) -> str:
        return " ".join(fmt(float(x) + 0.0) for x in v)  # + 0.0: -0.0 is written as 0

    children: list[list[int]] = [[] for _ in bvh.joints]
    roots: list[int] = []
    for i, j in enumerate(bvh.joints):
        (roots if j.parent < 0 else children[j.parent]).append(i)
    lines = ["HIERARCHY"]
    # iterative depth-first walk; "close" markers emit the closing brace
    todo: list[tuple[int, int, bool]] = [(r, 0, False) for r in reversed(roots)]
    order: list[int] = []
    while todo:
        i, depth, close = todo.pop()
        ind = "\t" * min(depth, _MAX_INDENT)  # capped: a deep chain would make the text quadratic in its depth
        j = bvh.joints[i]
        if close:
            if j.end_site is not None:
                lines += [f"{ind}\tEnd Site", f"{ind}\t{{", f"{ind}\t\tOFFSET {vec(j.end_site)}", f"{ind}\t}}"]
            lines.append(f"{ind}}}")
            continue
        order.append(i)
        lines += [f"{ind}{'ROOT' if j.parent < 0 else 'JOINT'} {j.name}", f"{ind}{{", f"{ind}\tOFFSET {vec(j.offset)}"]
        if j.channels:
            lines.append(f"{ind}\tCHANNELS {len(j.channels)} {' '.join(j.channels)}")
        todo.append((i, depth, True))
        todo += [(c, depth + 1, False) for c in reversed(children[i])]
    if order != list(range(bvh.n_joints)):
        raise ValueError("joints are not in depth-first order (children after their parent, subtrees contiguous)")
    lines += ["MOTION", f"Frames: {bvh.n_frames}", f"Frame Time: {float(bvh.frame_time)!r}"]
    head = "\n".join(lines) + "\n"
    if bvh.n_frames == 0 or bvh.n_channels == 0:
        return head + ("\n" * bvh.n_frames if bvh.n_channels == 0 else "")
    return head + _motion_text(bvh.motion, precision)


def write_bvh(bvh: BVH, path: str | os.PathLike[str], *, precision: int | None = None) -> Path:
    """Write ``bvh`` to ``path`` atomically (temporary file in the same folder, then ``os.replace``).

    A crash or error while writing leaves any previous file at ``path``
    untouched and no partial file behind.

    Parameters
    ----------
    bvh : BVH
    path : str or PathLike
    precision : int, optional
        See :func:`format_bvh`.

    Returns
    -------
    Path
        The path written.
    """
    p = Path(path)
    text = format_bvh(bvh, precision=precision)
    return write_text_atomic(p, text)
