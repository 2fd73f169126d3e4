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

    A column that holds one value in every frame (unused fingers, fixed
    channels) is formatted once. When every other column has a fixed-point
    form (:func:`_column_formats`) the digits are worked out with numpy
    (:func:`_fixed_point_rows`); otherwise one row format serves all frames
    in a single C-level ``%`` over the values. Never a Python loop per frame
    or value.
    """
    motion = motion + 0.0  # -0.0 + 0.0 is +0.0: no "-0" in the file
    const = (motion == motion[:1]).all(axis=0)
    varies = np.flatnonzero(~const)
    fmts = [""] * motion.shape[1]
    for c, f in zip(np.flatnonzero(const), _column_formats(motion[:1, const], precision)):
        fmts[int(c)] = f % float(motion[0, c])  # the text itself
    for c, f in zip(varies, _column_formats(motion[:, varies], precision)):
        fmts[int(c)] = f
    if varies.size and all(fmts[int(c)][-1] == "f" for c in varies):
        decimals = {int(c): int(fmts[int(c)][2:-1]) for c in varies}
        return _fixed_point_rows(motion, {c: t for c, t in enumerate(fmts) if c not in decimals}, decimals)
    for c in np.flatnonzero(const):
        fmts[int(c)] = fmts[int(c)].replace("%", "%%")
    row = " ".join(fmts) + "\n"
    if varies.size == 0:
        return row * motion.shape[0]
    return (row * motion.shape[0]) % tuple(motion[:, varies].ravel().tolist())


#: Values the vectorised writer formats at a time (a block of rows; bounds its temporaries).
_BLOCK_VALUES = 1 << 16


def _fixed_point_rows(motion: np.ndarray, texts: dict[int, str], decimals: dict[int, int]) -> str:
    """Rows of ``motion`` ``(F, C)``: column ``c`` is ``texts[c]`` in every row, or else
    ``'%.{d}f' % value`` with ``d = decimals[c]``, the same characters as ``%`` writes.

    Valid for columns that :func:`_column_formats` gives ``%.{d}f``: every
    value is ``n / 10**d`` for an integer ``|n| < 1e15`` (exact in float64),
    so ``n = rint(|x| * 10**d)`` and its decimal digits are found by float
    division by 10 (exact on such integers). Each value is built right-aligned
    in a cell of bytes padded with NULs, which are then deleted
    (``bytes.translate``).
    """
    F, C = motion.shape
    groups: dict[int, list[int]] = {}
    for c, d in decimals.items():
        groups.setdefault(d, []).append(c)
    width = {d: 1 + len(str(int(np.rint(np.abs(motion[:, cols]).max() * 10.0**d)) // 10**d)) + d + (d > 0)
             for d, cols in groups.items()}  # sign, integer digits, point, decimals
    W = max([*width.values(), *(len(t) for t in texts.values())])
    template = np.zeros((C, W + 1), dtype=np.uint8)  # a row of cells; the last byte separates
    for c, t in texts.items():
        template[c, W - len(t) : W] = np.frombuffer(t.encode("ascii"), dtype=np.uint8)
    template[:, W] = ord(" ")
    template[-1, W] = ord("\n")
    step = max(1, _BLOCK_VALUES // C)
    parts = []
    for r0 in range(0, F, step):
        block = motion[r0 : r0 + step]
        cells = np.empty((len(block), C, W + 1), dtype=np.uint8)
        cells[:] = template
        for d, cols in groups.items():
            cells[:, cols, W - width[d] : W] = _fixed_point_cells(block[:, cols], d, width[d])
        parts.append(cells.tobytes().translate(None, b"\0"))
    return b"".join(parts).decode("ascii")


def _fixed_point_cells(x: np.ndarray, d: int, w: int) -> np.ndarray:
    """``'%.{d}f' % v`` of every ``v`` of ``x`` ``(n, G)``, right-aligned in ``w`` bytes, NUL-padded:
    ``(n, G, w)`` uint8. ``x`` holds values ``m / 10**d`` (see :func:`_fixed_point_rows`)."""
    a = np.rint(np.abs(x) * 10.0**d)  # the digits as an integer, exact in float64
    pending = np.signbit(x) & (a > 0)  # a '-' still to be written left of the digits
    cells = np.zeros(x.shape + (w,), dtype=np.uint8)
    q, t = np.empty_like(a), np.empty_like(a)
    pos = w - 1
    n_digits = w - 1 - (d > 0)  # the widest value's digits
    for j in range(n_digits):
        if d and j == d:
            cells[..., pos] = ord(".")
            pos -= 1
        np.divide(a, 10.0, out=q)
        np.floor(q, out=q)
        np.multiply(q, -10.0, out=t)
        t += a  # the digit
        t += ord("0")
        if j > d:  # left of the units digit: a digit while some remain, then the sign, then nothing
            shown = a > 0
            sign = pending & ~shown
            t *= shown
            t += sign * float(ord("-"))
            pending &= shown
        cells[..., pos] = t
        a, q = q, a
        pos -= 1
    cells[..., 0] += pending * np.uint8(ord("-"))  # the widest negatives: sign in the first byte
    return cells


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
