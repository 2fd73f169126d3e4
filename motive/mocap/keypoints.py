"""3D keypoint files (joint positions, no rotations) as captures: :func:`read_keypoints`.

Formats (chosen by suffix, then content; :func:`keypoint_kind`)
------------------------------------------------------------------
``.csv``
    A header naming each point's ``x``/``y``/``z`` columns (``HipCenterX``,
    ``hip_center_x``, ``Hip Center.X``: the point's name, then the axis
    letter, case and separators ignored), and an optional time column
    (``time``, ``timestamp``, ``t``, ``seconds``). Its unit: milliseconds
    when its name says ``ms`` (``time_ms``, ``Timestamp (ms)``); seconds
    when its name says seconds (``time``, ``t``, ``seconds``, ``sec``,
    ``times``, ``time_s``, ``timestamp_s``), whatever its steps; only an
    ambiguous name (``timestamp``, ``ts``) is read as milliseconds when its
    median step is a second or more, as the Kinect SDK's millisecond
    ``Timestamp`` at 30 Hz is, and as seconds otherwise. Columns that
    name no point's axis are ignored. Delimiter ``,``, ``;`` or tab (the
    one the header uses most). An empty cell or ``nan`` is a lost point.
    A header cell is at most :data:`MAX_NAME_LENGTH` characters.
``.txt`` (whitespace tables with a declared layout)
    The first line may declare it, ``# layout: NAME``; otherwise it is told
    from the numbers per line (4: ``msr-action3d``; 61 with integer frame
    numbers first: ``utkinect``). Layouts:

    * ``msr-action3d``: one point a line, ``x y z confidence``, 20 lines a
      frame in MSR Action3D's order (left shoulder, right shoulder, neck,
      spine, left hip, right hip, hip centre, left/right elbow, wrist, hand,
      knee, ankle, foot, head); Kinect v1 points; 15 frames a second.
    * ``utkinect``: one frame a line, the video frame number (30 Hz) then 20
      points ``x y z`` in the Kinect SDK's order (``kinect-v1``). A row that
      repeats the previous frame number is the same video frame: it is
      dropped (counted with the lost frames).
    * ``rows``: one frame a line, the skeleton's points ``x y z`` in its order.
    * ``time-rows``: as ``rows`` after a time in seconds.
``.npy`` / ``.npz``
    An array of shape ``(T, J, 3)`` in the skeleton's point order
    (``np.load`` with ``allow_pickle=False``, always); an ``.npz`` holds it as
    ``positions`` (or as its only array), optionally with ``times`` ``(T,)``
    seconds and ``joints`` ``(J,)`` point names.

Skeletons: the presets of :data:`motive.mocap.presets.KEYPOINT_PRESETS`
(``kinect-v1``, ``kinect-v2``, ``mediapipe-pose``, ``coco-17``, ``h36m-17``)
or a user mapping file as :func:`~motive.mocap.presets.load_mapping` reads
(motive joint -> point name), with a ``points`` list giving the order of a
file without a header.

Time: frames whose skeleton was lost (every point zero, or any point the
mapping uses NaN) are dropped and counted (a :class:`KeypointWarning`, and
:attr:`KeypointTrajectory.dropped_frames`); the rest are resampled (linear
interpolation) onto a regular grid from 0 at ``rate`` Hz, by default the
file's median rate. Time stamps that do not strictly increase, or a step
outside :data:`MIN_FRAME_TIME` to :data:`~motive.mocap.bvh_types.MAX_FRAME_TIME`
(:func:`~motive.mocap.bvh_types.check_frame_time`; a step within a relative
``1e-9`` of the minimum, decimal round-off, is the minimum), are refused
naming the row, as is a recording longer than
:data:`~motive.movement.MAX_SECONDS`; ``rate=`` (``--rate
HZ``) ignores the file's times and takes its frames ``1/rate`` apart. A file
without times is taken at its layout's rate (MSR Action3D 15 Hz) or its
skeleton's (:attr:`~motive.mocap.presets.KeypointPreset.rate`, 30 Hz).

Axes: every preset is right-handed. The vertical is taken from the
recording's own median torso (hip centre to neck), not from the camera's
``y``: a depth camera looks down on its subject by 6-20 degrees. The facing
and the body's size are handled as :func:`~motive.mocap.retarget.retarget_positions`
does (the pelvis faces ``+z`` at the first frame; size from the median
skeleton). What positions cannot give (a hand's twist without finger points,
so the palm's direction) is listed in :attr:`KeypointTrajectory.unknown_twist`.

Numbers are ASCII decimals, as in a BVH file (``1.5``, ``-2e-3``; an empty
CSV cell or ``nan`` is a lost point); cells are split on ASCII whitespace
only. The time column is not a coordinate: it may hold any finite value
(Unix epoch seconds, a millisecond counter), and the recording's length
from its first time is at most :data:`~motive.movement.MAX_SECONDS`.
Every time step, and the frame time of the resampled grid, is checked by
:func:`~motive.mocap.bvh_types.check_frame_time`, as a BVH frame time is.

Bounds (each refused in one line before anything of its size is allocated):
:data:`MAX_FILE_BYTES` per file, :data:`MAX_LINE_BYTES` per line,
:data:`MAX_CELLS` cells per line, :data:`MAX_POINTS` points per frame,
:data:`MAX_POINT_FRAMES` frames x points.

Every bad file is one :class:`KeypointError` naming the file and the line
(row) and column or point at fault, with the remedy where there is one.
"""

from __future__ import annotations

import csv
import difflib
import json
import math
import os
import re
import tokenize
import tomllib
import warnings
import zipfile
import zlib
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Iterable, Iterator, Mapping, Union

import numpy as np
from numpy.typing import NDArray

from .._text import did_you_mean
from ..body import MAX_LENGTH, Body, default_body
from ..kinematics import Trajectory, forward_kinematics
from ..movement import MAX_SECONDS, SuperMovement
from .bvh_parse import _NUMBER  # the BVH parser's ASCII number: one rule for every capture's numbers
from .bvh_types import MAX_FRAME_TIME, MIN_FRAME_TIME, check_frame_time  # one frame-time rule, BVH or keypoints
from .presets import KEYPOINT_PRESETS, KeypointPreset, SkeletonMapping, mapping_from_dict
from .retarget import IncompleteMappingError, Retargeted, required_joints, retarget_positions

__all__ = ["KeypointError", "KeypointWarning", "KeypointTrajectory", "Keypoints", "read_keypoints",
           "read_keypoint_positions", "keypoints_from_array", "keypoint_kind", "trajectory_from_keypoints", "KEYPOINT_SUFFIXES",
           "LAYOUTS", "MIN_FRAME_TIME", "MAX_POINT_FRAMES", "MAX_COORDINATE", "MAX_NAME_LENGTH", "MAX_FILE_BYTES",
           "MAX_LINE_BYTES", "MAX_POINTS", "MAX_CELLS"]

Array = NDArray[np.float64]

#: Most frames x points a file may hold, before and after resampling (2,000,000: 100,000 frames of a
#: 20-point Kinect skeleton, 1.9 hours at 15 Hz; about 50 MB of positions and 200 MB at the peak of
#: retargeting onto the 20-joint default body), so memory stays bounded whatever the file or ``rate`` says.
MAX_POINT_FRAMES = 2_000_000

#: Largest coordinate magnitude accepted (10^6, as :data:`motive.body.MAX_LENGTH`: metres). Not applied to
#: times: a time column may hold epoch seconds or a millisecond counter; its span is bounded by MAX_SECONDS.
MAX_COORDINATE = MAX_LENGTH

#: Longest header cell (column name) or ``.npz`` point name, characters: 200. Real point names have under
#: 30 (``ShoulderCenterX``, ``left_wrist_y``); 200 leaves room for a namespace or a file's own prefixes.
MAX_NAME_LENGTH = 200

#: Most points a frame: 1,000 (MediaPipe has 33, Kinect v2 25, a dense marker set a few hundred).
MAX_POINTS = 1_000

#: Most cells a line (header or row): 4,001, an ``x y z`` and a confidence column for each of
#: :data:`MAX_POINTS` points, and a time. Checked on the header or first line before any buffer is sized.
MAX_CELLS = 4 * MAX_POINTS + 1

#: Longest line, bytes: 1 MiB, :data:`MAX_CELLS` cells of 256 bytes (a name of MAX_NAME_LENGTH characters or
#: a number of 25, quoted, with room); a line is never read whole beyond it.
MAX_LINE_BYTES = 1 << 20

#: Largest keypoint file, bytes: 256 MiB. :data:`MAX_POINT_FRAMES` points of 3 coordinates of about 12
#: characters are 72 MB of text, with times and separators under 100 MB; a float64 ``.npy`` of them is 48 MB.
#: Checked on the file's size before it is read.
MAX_FILE_BYTES = 256 << 20

#: Relative round-off tolerated in a time step at :data:`MIN_FRAME_TIME` (time stamps written as decimals):
#: a step within it of the minimum is taken as exactly the minimum, before :func:`check_frame_time`.
_ROUND_OFF = 1e-9

#: Suffixes read as keypoint files (lower case).
KEYPOINT_SUFFIXES = (".csv", ".txt", ".npy", ".npz")

#: MSR Action3D's point order, in ``kinect-v1`` names.
MSR_ORDER = ("ShoulderLeft", "ShoulderRight", "ShoulderCenter", "Spine", "HipLeft", "HipRight", "HipCenter",
             "ElbowLeft", "ElbowRight", "WristLeft", "WristRight", "HandLeft", "HandRight", "KneeLeft", "KneeRight",
             "AnkleLeft", "AnkleRight", "FootLeft", "FootRight", "Head")

#: Whitespace-table layouts (see the module docs).
LAYOUTS = ("msr-action3d", "utkinect", "rows", "time-rows")

#: Time column names that say seconds (never guessed to be milliseconds).
_SECONDS_NAMES = {"time", "t", "seconds", "sec", "secs", "times", "time_s", "timestamp_s"}
#: Time column names that do not say their unit: milliseconds when the median step is a second or more.
_AMBIGUOUS_TIME_NAMES = {"timestamp", "ts"}
_TIME_NAMES = _SECONDS_NAMES | _AMBIGUOUS_TIME_NAMES
_MS_WORDS = ("milliseconds", "millisecond", "msec", "ms")
_AXIS_SEPARATORS = "_.:-[("

_ASCII_SPACE = " \t\n\r\v\f"
#: One number cell: the BVH parser's ASCII number (atomic: no backtracking into it) or ``nan``.
_CELL = r"(?>" + _NUMBER.pattern.removesuffix("\\Z") + r"|[+-]?[nN][aA][nN])"
_CELL_RE = re.compile(_CELL + r"\Z")
#: A whitespace table's line of numbers, checked whole with one match (ASCII spaces only between cells).
_TABLE_LINE = re.compile(r"[ \t\v\f]*+" + _CELL + r"(?:[ \t\v\f]++" + _CELL + r")*+[ \t\r\n\v\f]*+\Z")
#: A CSV row's chosen cells joined by U+001F, checked whole with one match (a cell may be empty: lost).
_CSV_CELLS = re.compile(r"[ \t\v\f]*+(?:" + _CELL + r")?+[ \t\r\n\v\f]*+(?:\x1f[ \t\v\f]*+(?:" + _CELL
                        + r")?+[ \t\r\n\v\f]*+)*+\Z")
_SPLIT = re.compile(r"[ \t\n\r\v\f]+")


def _time_key(low: str) -> tuple[str, bool]:
    """A lower-case header cell without its millisecond suffix, and whether it had one.

    ``time (ms)``, ``timestamp[msec]``, ``t-ms``, ``time_ms``, ``timems``: ``("time", True)``. Linear in the
    cell's length (string methods, no backtracking pattern).
    """
    s = low.rstrip()
    if s.endswith((")", "]")):
        s = s[:-1].rstrip()
    for w in _MS_WORDS:
        if s.endswith(w):
            s = s[: -len(w)].rstrip()
            if s.endswith(("(", "[")):
                s = s[:-1]
            i = len(s)
            while i and (s[i - 1].isspace() or s[i - 1] in "-."):
                i -= 1
            return s[:i].strip("_ "), True
    return low.strip("_ "), False


def _axis(h: str) -> tuple[str, str] | None:
    """``(point, axis letter)`` of a header cell naming a point's axis (``HipCenterX``, ``hip_center.x``,
    ``Hip Center [X]``), or None. Linear in the cell's length."""
    s = h[:-1] if h.endswith((")", "]")) else h
    if not s or s[-1] not in "xyzXYZ":
        return None
    i = len(s) - 1
    while i and (s[i - 1].isspace() or s[i - 1] in _AXIS_SEPARATORS):
        i -= 1
    return s[:i], s[-1].lower()


class KeypointError(ValueError):
    """A keypoint file that cannot be read: one line naming the file, and the line (row) and column at fault."""


class KeypointWarning(UserWarning):
    """A note on a keypoint file read (frames dropped where the skeleton was lost)."""


@dataclass(frozen=True, eq=False)
class KeypointTrajectory(Trajectory):
    """A :class:`~motive.kinematics.Trajectory` read from joint positions, with what positions could not say.

    Attributes
    ----------
    unknown_twist : tuple of str
        Body joints whose turn about their own segment (or whole orientation)
        the points do not give (:attr:`~motive.mocap.retarget.Retargeted.unknown_twist`):
        their orientations in the trajectory are placeholders, not measurements.
    dropped_frames : int
        Frames of the file left out because the skeleton was lost in them.
    retargeted : Retargeted or None
        The retargeting's details (mapping, facing, capture positions).
    """

    unknown_twist: tuple[str, ...] = ()
    dropped_frames: int = 0
    retargeted: Retargeted | None = None


@dataclass(frozen=True, eq=False)
class Keypoints:
    """A keypoint file's points, on a regular grid: what :func:`read_keypoint_positions` returns.

    Attributes
    ----------
    names : tuple of str
        Point names (the skeleton's, then its derived points).
    positions : ndarray, shape ``(T, J, 3)``
        Finite, levelled (``+y`` up), in the skeleton's units.
    times : ndarray, shape ``(T,)``
        Seconds from 0, regular.
    mapping : SkeletonMapping
    rate : float
        Frames per second of ``times``.
    dropped_frames : int
    frames_read : int
        Frames (rows) the file held.
    """

    names: tuple[str, ...]
    positions: Array
    times: Array
    mapping: SkeletonMapping
    rate: float
    dropped_frames: int
    frames_read: int


def _norm(name: str) -> str:
    return re.sub(r"[^0-9a-z]", "", name.lower())


def _cut(text: object) -> str:
    s = str(text)
    return s if len(s) <= 80 else s[:77] + "..."


def keypoint_kind(path: str | os.PathLike[str]) -> str | None:
    """``"bvh"``, ``"keypoints"`` or ``None`` for a path: the one place the file kind is decided.

    By suffix (``.bvh``; :data:`KEYPOINT_SUFFIXES`); a ``.txt`` or ``.csv``
    that exists and begins ``HIERARCHY`` is a BVH.
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix == ".bvh":
        return "bvh"
    if suffix not in KEYPOINT_SUFFIXES:
        return None
    if suffix in (".txt", ".csv") and p.is_file():
        try:
            with open(p, "rb") as fh:
                if fh.read(64).lstrip().upper().startswith(b"HIERARCHY"):
                    return "bvh"
        except OSError:
            pass
    return "keypoints"


# ------------------------------------------------------------------------------------------------ skeletons

@dataclass(frozen=True)
class _Skeleton:
    name: str
    names: tuple[str, ...] | None  # file order of a headerless file (None: unknown)
    mapping: SkeletonMapping
    derived: Mapping[str, tuple[str, ...]]
    rate: float


#: What ``skeleton=`` takes: a preset name, a mapping file, a dict, a mapping or a preset, or ``None`` (detect).
SkeletonArg = Union[str, "os.PathLike[str]", Mapping, SkeletonMapping, KeypointPreset, None]


def _skeleton(path: Path, skeleton: SkeletonArg) -> _Skeleton | None:
    """The skeleton a ``--skeleton`` value names (``None``: to be detected from the file)."""
    if skeleton is None:
        return None
    if isinstance(skeleton, KeypointPreset):
        return _Skeleton(skeleton.name, skeleton.names, skeleton.mapping, skeleton.derived, skeleton.rate)
    if isinstance(skeleton, SkeletonMapping):
        return _Skeleton(skeleton.name, None, skeleton, {}, 30.0)
    if isinstance(skeleton, Mapping):
        data = dict(skeleton)
        points = data.pop("points", None)
        return _user(path, data, points, "user")
    text = os.fspath(skeleton)
    if text.lower() in KEYPOINT_PRESETS:
        return _skeleton(path, KEYPOINT_PRESETS[text.lower()])
    mp = Path(text)
    if mp.suffix.lower() in (".toml", ".json"):
        if not mp.is_file():
            raise KeypointError(f"{mp}: no such mapping file")
        try:
            raw = mp.read_text(encoding="utf-8")
            data = json.loads(raw) if mp.suffix.lower() == ".json" else tomllib.loads(raw)
        except (OSError, UnicodeDecodeError, ValueError, tomllib.TOMLDecodeError) as exc:
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise KeypointError(f"{mp}: not a valid mapping: {_cut(first)}") from None
        if not isinstance(data, dict):
            raise KeypointError(f"{mp}: a mapping must be a table of motive joint -> point name")
        points = data.pop("points", None)
        return _user(mp, data, points, mp.stem)
    close = difflib.get_close_matches(text.lower(), list(KEYPOINT_PRESETS), n=1)
    hint = f"did you mean {close[0]!r}? " if close else ""
    raise KeypointError(f"{path}: unknown skeleton {_cut(text)!r} for a keypoint file: {hint}give a preset "
                        f"({', '.join(KEYPOINT_PRESETS)}) or a .toml/.json mapping file")


def _user(where: Path, data: dict, points: object, default_name: str) -> _Skeleton:
    data.setdefault("scale", 1.0)  # keypoints are metres unless the mapping says otherwise
    try:
        m = mapping_from_dict(data, default_name=default_name)
    except ValueError as exc:
        raise KeypointError(f"{where}: {_cut(exc)}") from None
    names = None
    if points is not None:
        if not isinstance(points, (list, tuple)) or not all(isinstance(p, str) for p in points) or not points:
            raise KeypointError(f"{where}: 'points' must be a list of point names (the order of a file without "
                                "a header)")
        names = tuple(points)
    return _Skeleton(m.name, names, replace(m, up="y"), {}, 30.0)


def _detect(path: Path, names: Iterable[str]) -> _Skeleton:
    """The preset whose point names a header uses most."""
    have = {_norm(n) for n in names}
    scores = {k: sum(_norm(n) in have for n in p.names) for k, p in KEYPOINT_PRESETS.items()}
    best = max(scores, key=lambda k: scores[k])
    p = KEYPOINT_PRESETS[best]
    if scores[best] < 6 or _norm(p.names[0]) not in have and best in ("kinect-v1", "kinect-v2", "h36m-17"):
        shown = ", ".join(list(names)[:6])
        raise KeypointError(f"{path}: line 1: cannot tell the skeleton of the points {_cut(shown)}...: give "
                            f"--skeleton ({', '.join(KEYPOINT_PRESETS)}) or a mapping file")
    return _skeleton(path, p)


def _by_count(path: Path, n_points: int, what: str) -> _Skeleton:
    """The preset with ``n_points`` points, for a file without names."""
    fits = [p for p in KEYPOINT_PRESETS.values() if len(p.names) == n_points]
    if len(fits) == 1:
        return _skeleton(path, fits[0])
    sizes = ", ".join(f"{k} {len(p.names)}" for k, p in KEYPOINT_PRESETS.items())
    which = " or ".join(p.name for p in fits) if fits else "no preset"
    raise KeypointError(f"{path}: {what} {n_points} points, which fits {which}: give --skeleton "
                        f"(points per preset: {sizes})")


# ------------------------------------------------------------------------------------------------ raw reading

@dataclass
class _Raw:
    positions: Array  # (N, J, 3), NaN where lost
    names: tuple[str, ...] | None
    times: Array | None  # (N,) seconds, as the file says
    rows: list[int] | NDArray[np.intp]  # file line (1-based) or index (0-based, ``row_word``) of each frame
    row_word: str = "line"
    skeleton: _Skeleton | None = None
    rate: float | None = None
    repeats: int = 0


def _check_cells(path: Path, n: int) -> None:
    if n > MAX_POINT_FRAMES:
        raise KeypointError(f"{path}: more than {MAX_POINT_FRAMES:,} frames x points (MAX_POINT_FRAMES); "
                            "split the recording")


def _numbers(path: Path, cells: list[str], line: int, columns: list[str] | None, offset: int = 0,
             checked: bool = False, time_index: int | None = None) -> Array:
    """Cells as finite floats (an empty cell or ``nan``: NaN); one :class:`KeypointError` naming line and column.

    ``checked``: every cell already matched the ASCII number rule (one match of the whole line). The cell
    ``time_index`` is a time: finite, but not bounded by :data:`MAX_COORDINATE`.
    """
    a = None
    if checked:
        try:
            a = np.array(cells, dtype=np.float64)
        except ValueError:  # an empty cell
            a = None
    if a is None:
        a = np.empty(len(cells))
        for i, c in enumerate(cells):
            c = c.strip(_ASCII_SPACE)
            if not c:
                a[i] = math.nan
                continue
            if _CELL_RE.match(c):
                a[i] = float(c)
                continue
            col = f"column {columns[i]!r}" if columns else f"column {i + 1 + offset}"
            try:
                v = float(c)
            except ValueError:
                v = 0.0
            if math.isinf(v) and c.strip("+-").lower() in ("inf", "infinity"):
                raise KeypointError(f"{path}: line {line}, {col}: {_cut(c)} is not a finite number within "
                                    f"+-{MAX_COORDINATE:g}")
            raise KeypointError(f"{path}: line {line}, {col}: not a number: {_cut(c)!r} (ASCII decimals, as "
                                "'-1.25e-3', or an empty cell or nan for a lost point)")
    bad = np.abs(a) > MAX_COORDINATE  # NaN (lost) compares False, an infinity True
    if time_index is not None:
        bad[time_index] = math.isinf(a[time_index])  # a time: any finite value
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        col = f"column {columns[i]!r}" if columns else f"column {i + 1 + offset}"
        if i == time_index:
            raise KeypointError(f"{path}: line {line}, {col}: time {_cut(cells[i].strip())} is not a finite number")
        raise KeypointError(f"{path}: line {line}, {col}: {_cut(cells[i].strip())} is not a finite number within "
                            f"+-{MAX_COORDINATE:g}")
    return a


class _Rows:
    """A growing ``(n, width)`` float buffer (capacity doubling): a text file's numbers without a Python
    object per cell."""

    def __init__(self, width: int) -> None:
        self.a = np.empty((64, width))
        self.n = 0

    def add(self, row: Array) -> None:
        if self.n == len(self.a):
            self.a = np.concatenate([self.a, np.empty_like(self.a)])
        self.a[self.n] = row
        self.n += 1

    def done(self) -> Array:
        return self.a[: self.n]


def _lines(path: Path) -> Iterator[tuple[int, str]]:
    """``(line number, text)`` of a text file, streamed; not UTF-8 or a NUL is one :class:`KeypointError`."""
    with open(path, "rb") as fh:
        ln = 0
        while True:
            raw = fh.readline(MAX_LINE_BYTES + 1)
            if not raw:
                return
            ln += 1
            if len(raw) > MAX_LINE_BYTES:
                raise KeypointError(f"{path}: line {ln}: longer than {MAX_LINE_BYTES:,} bytes (MAX_LINE_BYTES): not "
                                    "a keypoint table")
            if b"\x00" in raw:
                raise KeypointError(f"{path}: line {ln}: a NUL character: not a text table")
            try:
                line = raw.decode("utf-8-sig" if ln == 1 else "utf-8")
            except UnicodeDecodeError:
                raise KeypointError(f"{path}: line {ln}: not UTF-8 text") from None
            yield ln, line


def _read_csv(path: Path) -> _Raw:
    lines = _lines(path)
    ln, first = 0, ""
    for ln, first in lines:
        if first.strip():
            break
    if not first.strip():
        raise KeypointError(f"{path}: empty file")
    delim = max(",;\t", key=first.count)
    hl = ln
    if first.count(delim) + 1 > MAX_CELLS:
        raise KeypointError(f"{path}: line {hl}: {first.count(delim) + 1:,} header cells, more than {MAX_CELLS:,} "
                            f"(MAX_CELLS: {MAX_POINTS:,} points of x, y, z and a confidence, and a time)")
    try:
        header = [h.strip().lstrip("\ufeff") for h in next(csv.reader([first], delimiter=delim), [])]
    except csv.Error as exc:
        raise KeypointError(f"{path}: line {hl}: not a CSV header: {_cut(exc)}") from None
    for i, h in enumerate(header):
        if len(h) > MAX_NAME_LENGTH:
            raise KeypointError(f"{path}: line {hl}, column {i + 1}: a column name of {len(h):,} characters, more "
                                f"than {MAX_NAME_LENGTH} (MAX_NAME_LENGTH)")
    points: dict[str, dict[str, int]] = {}
    shown: dict[str, str] = {}
    time_col, time_ms, time_guess = None, False, False
    for i, h in enumerate(header):
        low = h.lower()
        key, is_ms = _time_key(low)
        if key in _TIME_NAMES or low in _TIME_NAMES:
            if time_col is not None:
                raise KeypointError(f"{path}: line {hl}: two time columns, {header[time_col]!r} and {_cut(h)!r}")
            time_col, time_ms = i, is_ms
            time_guess = not is_ms and key in _AMBIGUOUS_TIME_NAMES and low not in _SECONDS_NAMES
            continue
        m = _axis(h)
        if m and m[0].strip():
            base = _norm(m[0])
            if not base:
                continue
            axis = m[1]
            if axis in points.setdefault(base, {}):
                raise KeypointError(f"{path}: line {hl}: column {_cut(h)!r} repeats point "
                                    f"{_cut(m[0])!r}'s {axis}")
            points[base][axis] = i
            shown.setdefault(base, m[0].strip())
    complete = {b: c for b, c in points.items() if len(c) == 3}
    if not complete:
        raise KeypointError(f"{path}: line {hl}: no point columns (a header names each point's x, y and z: "
                            "Timestamp,HipCenterX,HipCenterY,HipCenterZ,...)")
    order = list(complete)
    per = len(order)
    _check_cells(path, per)
    if per > MAX_POINTS:
        raise KeypointError(f"{path}: line {hl}: {per:,} points a frame, more than {MAX_POINTS:,} (MAX_POINTS)")
    cols = [complete[b][a] for b in order for a in "xyz"] + ([time_col] if time_col is not None else [])
    names = [header[c] for c in cols]
    width = len(header)
    buf = _Rows(len(cols))
    line_of: list[int] = []

    def rows() -> Iterator[tuple[int, list[str]]]:
        for n, text in lines:
            if not text.strip():
                continue
            try:
                row = next(csv.reader([text], delimiter=delim))
            except csv.Error as exc:
                raise KeypointError(f"{path}: line {n}: {_cut(exc)}") from None
            yield n, row

    for n, row in rows():
        if len(row) != width:
            raise KeypointError(f"{path}: line {n}: {len(row)} cells, the header names {width}")
        _check_cells(path, (buf.n + 1) * per)
        cells = [row[c] for c in cols]
        ok = _CSV_CELLS.match("\x1f".join(cells)) is not None
        vals = _numbers(path, cells, n, names, checked=ok, time_index=3 * per if time_col is not None else None)
        if time_col is not None and math.isnan(vals[-1]):
            raise KeypointError(f"{path}: line {n}, column {header[time_col]!r}: no time; give --rate HZ to ignore "
                                "the file's times")
        buf.add(vals)
        line_of.append(n)
    if not buf.n:
        raise KeypointError(f"{path}: no frames after the header")
    data = buf.done()
    times = None
    if time_col is not None:
        times = data[:, -1].copy()
        if time_guess and len(times) > 1:  # a name that does not say its unit
            steps = np.diff(times)
            if np.all(steps > 0) and float(np.median(steps)) >= 1.0:  # a step of a second or more: milliseconds
                time_ms = True
        if time_ms:
            times = times / 1000.0
    pos = data[:, : 3 * per].reshape(-1, per, 3)
    return _Raw(pos, tuple(shown[b] for b in order), times, line_of)


def _read_table(path: Path) -> _Raw:
    layout = None
    buf: _Rows | None = None
    first_ln, width, points_a_line, timed = 0, 0, 1, False
    line_of: list[int] = []
    for ln, line in _lines(path):
        s = line.strip(_ASCII_SPACE)
        if not s:
            continue
        if s.startswith("#"):
            m = re.match(r"#[ \t]*+layout[ \t]*+[:=][ \t]*+([^ \t\n\r\v\f]+)", s, re.IGNORECASE)
            if m and buf is None and layout is None:
                layout = m.group(1).lower()
                if layout not in LAYOUTS:
                    raise KeypointError(f"{path}: line {ln}: unknown layout {_cut(m.group(1))!r}; layouts: "
                                        f"{', '.join(LAYOUTS)}")
            continue
        ok = _TABLE_LINE.match(s) is not None
        cells = s.split() if ok else _SPLIT.split(s)  # ASCII only when ok: str.split is ASCII splitting
        if buf is None:  # the first line of numbers fixes the width (and, undeclared, the layout)
            first_ln, width = ln, len(cells)
            if width > MAX_CELLS:
                raise KeypointError(f"{path}: line {ln}: {width:,} numbers, more than {MAX_CELLS:,} (MAX_CELLS: "
                                    f"{MAX_POINTS:,} points of x, y, z and a confidence, and a time)")
            if layout is None:
                if width == 4:
                    layout = "msr-action3d"
                elif width == 61 and re.fullmatch(r"[0-9]+", cells[0]):
                    layout = "utkinect"
                else:
                    raise KeypointError(f"{path}: line {ln}: cannot tell the table's layout ({width} numbers a line): "
                                        f"declare it on the first line, '# layout: NAME' ({', '.join(LAYOUTS)})")
            if layout == "msr-action3d" and width != 4:
                raise KeypointError(f"{path}: line {ln}: {width} numbers, the msr-action3d layout has 4 a line "
                                    "(x y z confidence)")
            timed = layout in ("utkinect", "time-rows")
            per = width - (1 if timed else 0)
            if per <= 0 or per % 3 and layout != "msr-action3d":
                raise KeypointError(f"{path}: line {ln}: {width} numbers: the {layout} layout needs "
                                    f"{'a time then ' if timed else ''}x y z for each point")
            if layout == "utkinect" and per != 60:
                raise KeypointError(f"{path}: line {ln}: {per // 3} points, the utkinect layout has 20")
            if layout != "msr-action3d" and per // 3 > MAX_POINTS:
                raise KeypointError(f"{path}: line {ln}: {per // 3:,} points a frame, more than {MAX_POINTS:,} "
                                    "(MAX_POINTS)")
            points_a_line = 1 if layout == "msr-action3d" else per // 3
            buf = _Rows(width)
        if len(cells) != width:
            raise KeypointError(f"{path}: line {ln}: {len(cells)} numbers, line {first_ln} has {width}")
        _check_cells(path, (buf.n + 1) * points_a_line)
        buf.add(_numbers(path, cells, ln, None, checked=ok, time_index=0 if timed else None))
        line_of.append(ln)
    if buf is None:
        raise KeypointError(f"{path}: empty file (no numbers)")
    vals = buf.done()
    if layout == "msr-action3d":
        J = len(MSR_ORDER)
        if len(vals) % J:
            raise KeypointError(f"{path}: line {line_of[-1]}: {len(vals)} point lines, not a whole number of "
                                f"{J}-point frames (msr-action3d layout)")
        k = KEYPOINT_PRESETS["kinect-v1"]
        pos = vals[:, :3].reshape(-1, J, 3)[:, [MSR_ORDER.index(n) for n in k.names]]
        return _Raw(pos, k.names, None, line_of[::J], skeleton=_skeleton(path, k), rate=15.0)
    timed = layout in ("utkinect", "time-rows")
    times = None
    if timed:
        times = vals[:, 0].copy()
        if np.any(np.isnan(times)):
            i = int(np.flatnonzero(np.isnan(times))[0])
            raise KeypointError(f"{path}: line {line_of[i]}, column 1: no time; give --rate HZ to ignore the file's "
                                "times")
        vals = vals[:, 1:]
    pos = vals.reshape(len(vals), -1, 3)
    if layout == "utkinect":
        assert times is not None
        repeat = np.concatenate([[False], np.diff(times) == 0])
        keep = ~repeat
        k = KEYPOINT_PRESETS["kinect-v1"]
        return _Raw(pos[keep], k.names, times[keep] / 30.0, [ln for ln, r in zip(line_of, keep) if r],
                    skeleton=_skeleton(path, k), repeats=int(repeat.sum()))
    return _Raw(pos, None, times, line_of)


def _npy_header(path: Path, fh) -> tuple[tuple[int, ...], np.dtype]:  # type: ignore[no-untyped-def]
    fmt = np.lib.format
    try:
        version = fmt.read_magic(fh)
        shape, _, dtype = fmt.read_array_header_1_0(fh) if version == (1, 0) else fmt.read_array_header_2_0(fh)
    except (ValueError, OSError, EOFError, SyntaxError, TypeError, RecursionError, tokenize.TokenError) as exc:
        # numpy reads an old-style header with the tokenize module: a cut header ends in its TokenError
        raise KeypointError(f"{path}: not a .npy array: {_cut(exc)}") from None
    return tuple(int(x) for x in shape), dtype


def _read_npy(path: Path) -> _Raw:
    names = None
    times = None
    try:
        if path.suffix.lower() == ".npy":
            with open(path, "rb") as fh:
                shape, dtype = _npy_header(path, fh)
            key = None
            headers = {None: (shape, dtype)}
        else:
            with zipfile.ZipFile(path) as zf:
                members = [m for m in zf.namelist() if m.endswith(".npy")]
                headers = {}
                for m in members:
                    with zf.open(m) as fh:
                        headers[m[:-4]] = _npy_header(path, fh)
            arrays = [k for k, (s, _) in headers.items() if len(s) == 3]
            key = "positions" if "positions" in headers else (arrays[0] if len(arrays) == 1 else None)
            if key is None:
                among = ", ".join(map(str, headers)) or "none"
                raise KeypointError(f"{path}: no 'positions' array (T, J, 3) among {_cut(among)}")
            shape, dtype = headers[key]
    except KeypointError:
        raise
    except (zipfile.BadZipFile, OSError, zlib.error, NotImplementedError, RuntimeError, EOFError, ValueError) as exc:
        # zlib.error: corrupt deflate data; NotImplementedError: an unsupported compression method;
        # RuntimeError: an encrypted member ("password required")
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        what = "a readable .npz archive" if path.suffix.lower() == ".npz" else "a readable .npy array"
        raise KeypointError(f"{path}: not {what}: {_cut(first)}") from None
    if len(shape) != 3 or shape[2] != 3:
        raise KeypointError(f"{path}: positions of shape {shape}; the shape must be (frames, points, 3)")
    if dtype.kind not in "fiu":
        raise KeypointError(f"{path}: positions of dtype {dtype}; numbers are needed")
    _check_cells(path, shape[0] * shape[1])
    if shape[0] == 0 or shape[1] == 0:
        raise KeypointError(f"{path}: no frames (shape {shape})")
    try:
        if key is None:
            pos = np.asarray(np.load(path, allow_pickle=False), dtype=np.float64)
        else:
            with np.load(path, allow_pickle=False) as loaded:
                if "times" in headers:
                    ts, tdt = headers["times"]
                    if ts != (shape[0],) or tdt.kind not in "fiu" or tdt.itemsize > 16:
                        raise KeypointError(f"{path}: 'times' of shape {ts} and dtype {tdt}; ({shape[0]},) "
                                            "numbers needed")
                    times = np.asarray(loaded["times"], dtype=np.float64)
                if "joints" in headers:
                    js, jdt = headers["joints"]
                    if js != (shape[1],) or jdt.kind != "U":
                        raise KeypointError(f"{path}: 'joints' of shape {js} and dtype {jdt}; ({shape[1]},) "
                                            "names needed")
                    if jdt.itemsize // 4 > MAX_NAME_LENGTH:  # checked before the array is read: 4 bytes a character
                        raise KeypointError(f"{path}: 'joints' of dtype {jdt}: names of up to {jdt.itemsize // 4:,} "
                                            f"characters, more than {MAX_NAME_LENGTH} (MAX_NAME_LENGTH)")
                    names = tuple(str(x) for x in loaded["joints"])
                pos = np.asarray(loaded[key], dtype=np.float64)
    except KeypointError:
        raise
    except (ValueError, OSError, EOFError, zipfile.BadZipFile, KeyError, zlib.error, NotImplementedError,
            RuntimeError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise KeypointError(f"{path}: cannot read the array: {_cut(first)}") from None
    if pos.shape != shape:
        raise KeypointError(f"{path}: positions of shape {pos.shape}; expected {shape}")
    bad = np.isinf(pos) | (np.abs(np.nan_to_num(pos)) > MAX_COORDINATE)
    if np.any(bad):
        f, j, a = (int(x) for x in np.argwhere(bad)[0])
        raise KeypointError(f"{path}: frame {f}, point {j}, {'xyz'[a]}: {pos[f, j, a]!r} is not a finite number "
                            f"within +-{MAX_COORDINATE:g}")
    if times is not None:
        badt = ~np.isfinite(times)  # a time is not a coordinate: any finite value (its span is checked later)
        if np.any(badt):
            raise KeypointError(f"{path}: times[{int(np.flatnonzero(badt)[0])}]: not a finite number")
    return _Raw(pos, names, times, np.arange(shape[0]), row_word="frame")


def _read_raw(path: Path) -> _Raw:
    suffix = path.suffix.lower()
    if not path.is_file():
        raise KeypointError(f"{path}: no such file")
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise KeypointError(f"{path}: cannot read: {_cut(exc.strerror or exc)}") from None
    if size > MAX_FILE_BYTES:
        raise KeypointError(f"{path}: {size:,} bytes, more than {MAX_FILE_BYTES:,} (MAX_FILE_BYTES, 256 MiB): "
                            "split the recording")
    if suffix in (".npy", ".npz"):
        return _read_npy(path)
    if suffix == ".csv":
        return _read_csv(path)
    return _read_table(path)


# ------------------------------------------------------------------------------------------------ assembling

def _needed(sk: _Skeleton, body: Body, partial: bool) -> list[tuple[str, str]]:
    """``(motive joint, point)`` pairs the file must have: every mapped joint :func:`required_joints` lists."""
    req = set(required_joints(body))
    out = []
    for j, cands in sk.mapping.joints.items():
        if j in req and not partial:
            out.append((j, cands[0]))
    return out


def _assemble(path: Path, raw: _Raw, sk: _Skeleton, body: Body, partial: bool) -> tuple[tuple[str, ...], Array]:
    """The file's points named and completed with the skeleton's derived points, ``(names, (N, J, 3))``."""
    J = raw.positions.shape[1]
    if raw.names is not None:
        names = raw.names
    elif sk.names is not None:
        if len(sk.names) != J:
            raise KeypointError(f"{path}: {J} points a frame, skeleton {sk.name!r} has {len(sk.names)}; give the "
                                "matching --skeleton")
        names = sk.names
    else:
        raise KeypointError(f"{path}: the file does not name its points and the mapping {sk.name!r} has no "
                            "'points' list giving their order")
    index = {}
    for i, n in enumerate(names):
        index.setdefault(_norm(n), i)
    pos = raw.positions
    extra_names, extra = [], []
    for d, src in sk.derived.items():
        if all(_norm(s) in index for s in src):
            extra_names.append(d)
            extra.append(pos[:, [index[_norm(s)] for s in src]].mean(axis=1))
    if extra:
        pos = np.concatenate([pos, np.stack(extra, axis=1)], axis=1)
        names = tuple(names) + tuple(extra_names)
        for i, n in enumerate(extra_names, J):
            index.setdefault(_norm(n), i)
    missing = []
    for j, point in _needed(sk, body, partial):
        if not any(_norm(c) in index for c in sk.mapping.joints[j]):
            missing.append((j, point))
    if missing:
        j, point = missing[0]
        src = sk.derived.get(point)
        want = src if src else (point,)
        absent = [w for w in want if _norm(w) not in index]
        hint = did_you_mean(absent[0], list(names))
        where = f"{path}: line 1: no columns " if raw.row_word == "line" and raw.names is not None else f"{path}: no "
        header = raw.names is not None and raw.row_word == "line"
        cols = f" ({absent[0]}X, {absent[0]}Y, {absent[0]}Z)" if header else ""
        more = f" (and {len(missing) - 1} more joints)" if len(missing) > 1 else ""
        raise KeypointError(f"{where}point {absent[0]!r}{cols} for motive joint {j!r} of skeleton {sk.name!r}{more}"
                            f"{hint}; give the right --skeleton or a mapping (--partial carries missing joints "
                            "rigidly)")
    return tuple(names), pos


def _level(pos: Array, names: tuple[str, ...], mapping: SkeletonMapping) -> Array:
    """Positions turned so that the recording's median torso (base joint to neck) points along ``+y``."""
    from .retarget import swing  # noqa: PLC0415
    from .. import rotation as R  # noqa: PLC0415

    index = {_norm(n): i for i, n in enumerate(names)}

    def point(joint: str) -> int | None:
        return next((index[_norm(c)] for c in mapping.joints.get(joint, ()) if _norm(c) in index), None)

    lo = point("hip")
    hi = next((p for p in (point("neck"), point("head"), point("spine")) if p is not None), None)
    if lo is None or hi is None:
        return pos
    d = pos[:, hi] - pos[:, lo]
    n = np.linalg.norm(d, axis=-1)
    ok = n > 1e-9
    if not np.any(ok):
        return pos
    up = np.median(d[ok] / n[ok, None], axis=0)
    if np.linalg.norm(up) < 1e-9:
        return pos
    q = swing(up / np.linalg.norm(up), np.array([0.0, 1.0, 0.0]))
    return R.rotate(q, pos)


def _snap(steps: Array) -> Array:
    """Time steps within :data:`_ROUND_OFF` (relative) of :data:`MIN_FRAME_TIME` set to exactly the minimum."""
    near = np.abs(steps - MIN_FRAME_TIME) <= MIN_FRAME_TIME * _ROUND_OFF
    return np.where(near, MIN_FRAME_TIME, steps)


def _frame_time_reason(why: str | None) -> str:
    """:func:`check_frame_time`'s reason without its BVH remedy (``set 'Frame Time:' ...``)."""
    return (why or "").split("; set ")[0]


def read_keypoint_positions(path: str | os.PathLike[str], skeleton: SkeletonArg = None, rate: float | None = None, *,
                            body: Body | None = None, partial: bool = False) -> Keypoints:
    """A keypoint file's points, levelled and resampled onto a regular grid (module docs), not yet retargeted.

    Emits one :class:`KeypointWarning` when frames were dropped. Raises
    :class:`KeypointError` (one line naming the file and row) for every bad file.
    """
    p = Path(path)
    _check_rate(p, rate)
    return _on_grid(p, _read_raw(p), skeleton, rate, default_body() if body is None else body, partial)


def keypoints_from_array(positions: Array, names: Iterable[str] | None = None, times: Array | None = None,
                         skeleton: SkeletonArg = None, rate: float | None = None, *, body: Body | None = None,
                         partial: bool = False, source: str = "<array>") -> Keypoints:
    """Points held in memory, levelled and resampled as :func:`read_keypoint_positions` does a file's.

    The path a simulated sensor's output takes (:mod:`motive.generate.sensor`):
    the same lost-frame dropping, resampling, levelling and skeleton rules as
    an ``.npz`` holding ``positions``, ``times`` and ``joints``.

    Parameters
    ----------
    positions : ndarray, shape ``(T, J, 3)``
        In the skeleton's units and axes; a frame with any mapped point NaN,
        or every mapped point zero, is lost (dropped and counted).
    names : sequence of str, length ``J``, optional
        Point names; default the skeleton's own order.
    times : ndarray, shape ``(T,)``, optional
        Seconds; default frames ``1/rate`` (else the skeleton's rate) apart.
    skeleton, rate, body, partial
        As :func:`read_keypoints`.
    source : str
        What error messages and warnings name in place of a file.

    Raises
    ------
    KeypointError
        One line naming ``source`` and the frame or value at fault.
    """
    p = Path(source)
    _check_rate(p, rate)
    pos = np.asarray(positions, dtype=np.float64)
    if pos.ndim != 3 or pos.shape[2] != 3 or pos.shape[0] < 1:
        raise KeypointError(f"{p}: positions must have shape (T, J, 3) with T >= 1, got {pos.shape}")
    if np.any(np.isinf(pos)) or np.max(np.abs(np.nan_to_num(pos)), initial=0.0) > MAX_COORDINATE:
        raise KeypointError(f"{p}: positions must be finite (NaN for a lost point) and at most {MAX_COORDINATE:g} "
                            "in magnitude")
    _check_cells(p, pos.shape[0] * pos.shape[1])
    nm = None if names is None else tuple(str(n) for n in names)
    if nm is not None and len(nm) != pos.shape[1]:
        raise KeypointError(f"{p}: {len(nm)} names for {pos.shape[1]} points a frame; give one name a point")
    t = None
    if times is not None:
        t = np.asarray(times, dtype=np.float64)
        if t.shape != pos.shape[:1] or not np.all(np.isfinite(t)):
            raise KeypointError(f"{p}: times must be {pos.shape[0]} finite seconds, one a frame, got shape {t.shape}")
    raw = _Raw(pos, nm, t, np.arange(pos.shape[0]), row_word="frame")
    return _on_grid(p, raw, skeleton, rate, default_body() if body is None else body, partial)


def _check_rate(p: Path, rate: float | None) -> None:
    """Refuse a ``rate`` (``--rate HZ``) that is not a positive frame rate :func:`check_frame_time` accepts."""
    if rate is not None:
        if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not math.isfinite(rate) or rate <= 0:
            raise KeypointError(f"{p}: rate must be a positive number of frames per second, got {_cut(rate)!r}")
        why = check_frame_time(1.0 / rate)
        if why is not None:
            side = (f"above {1 / MIN_FRAME_TIME:g} Hz" if 1.0 / rate < MIN_FRAME_TIME else
                    f"below {1 / MAX_FRAME_TIME:g} Hz")
            raise KeypointError(f"{p}: --rate {rate:g} Hz is {side}: a {_frame_time_reason(why)}")


def _on_grid(p: Path, raw: _Raw, skeleton: SkeletonArg, rate: float | None, body: Body, partial: bool) -> Keypoints:
    """Raw points (a file's or an array's) named, lost frames dropped, resampled and levelled (module docs)."""
    sk = _skeleton(p, skeleton)
    if raw.skeleton is not None:
        if sk is not None and sk.name != raw.skeleton.name and not (sk.names is None and raw.names is not None):
            raise KeypointError(f"{p}: this layout holds {raw.skeleton.name} points; --skeleton {sk.name} does not fit")
        sk = sk or raw.skeleton
    if sk is None:
        sk = _detect(p, raw.names) if raw.names is not None else _by_count(p, raw.positions.shape[1], "frames of")
    names, pos = _assemble(p, raw, sk, body, partial)
    N = pos.shape[0]
    used = sorted({i for cands in sk.mapping.joints.values() for c in cands[:1]
                   for i, n in enumerate(names) if _norm(n) == _norm(c)})
    u = pos[:, used]
    lost = np.any(np.isnan(u), axis=(1, 2)) | np.all(np.nan_to_num(u) == 0.0, axis=(1, 2))
    word = raw.row_word
    rows = np.asarray(raw.rows)
    # the times each frame was taken at
    if rate is not None:
        dt = 1.0 / float(rate)
        t = np.arange(N) * dt
    elif raw.times is not None:
        t = raw.times
        with np.errstate(over="ignore", invalid="ignore"):
            steps = _snap(np.diff(t))  # inf where two finite times are further apart than a float holds
        bad = np.flatnonzero(~((steps >= MIN_FRAME_TIME) & (steps <= MAX_FRAME_TIME)))  # check_frame_time's bounds
        if len(bad):
            i = int(bad[0]) + 1
            reason = _frame_time_reason(check_frame_time(float(steps[i - 1])))
            why = ("does not increase" if steps[i - 1] <= 0 else
                   f"is {steps[i - 1]:.3g} s after the previous: a {reason}")
            raise KeypointError(f"{p}: {word} {rows[i]}: time {t[i]:.6g} s {why}; times must strictly increase "
                                f"{MIN_FRAME_TIME:g} s to {MAX_FRAME_TIME:g} s apart: give --rate HZ (rate=) to "
                                "ignore the file's times")
        dt = float(_snap(np.array([np.median(steps)]))[0]) if len(steps) else 1.0 / sk.rate
    else:
        dt = 1.0 / (raw.rate or sk.rate)
        t = np.arange(N) * dt
    why = check_frame_time(dt)  # the grid's frame time: what a BVH export of it will be checked by
    if why is not None:
        raise KeypointError(f"{p}: the resampled grid's {_frame_time_reason(why)}; give --rate HZ (rate=)")
    grid_rate = 1.0 / dt
    keep = ~lost
    if not np.any(keep):
        raise KeypointError(f"{p}: no frame holds a skeleton: all {N} frames are lost (every point zero or NaN)")
    dropped = int(np.sum(lost)) + raw.repeats
    if dropped:
        parts = [f"{int(np.sum(lost))} where the skeleton was lost (every point zero or NaN)"] if np.any(lost) else []
        if raw.repeats:
            parts.append(f"{raw.repeats} repeating the previous row's frame number")
        warnings.warn(KeypointWarning(f"{p}: dropped {dropped} of {N + raw.repeats} frames: {', '.join(parts)}"),
                      stacklevel=3)
    tk, pk = t[keep], pos[keep]
    duration = float(tk[-1] - tk[0])
    if not duration <= MAX_SECONDS:  # before the grid is sized
        given = f" at --rate {rate:g} Hz" if rate is not None else ""
        raise KeypointError(f"{p}: the recording lasts {duration:.6g} s{given}, more than {MAX_SECONDS:g} s "
                            "(motive.movement.MAX_SECONDS, about 11.6 days)"
                            + ("; check --rate" if rate is not None else "; check the time column or give --rate HZ"))
    n = int(math.floor(duration / dt + 1e-6)) + 1
    _check_cells(p, n * pos.shape[1])
    grid = np.arange(n) * dt
    if len(tk) == 1:
        out = pk[:1].copy()
        grid = np.zeros(1)
    else:
        x = tk - tk[0]
        i = np.clip(np.searchsorted(x, grid, side="right") - 1, 0, len(x) - 2)
        w = np.clip((grid - x[i]) / (x[i + 1] - x[i]), 0.0, 1.0)[:, None, None]
        out = pk[i] * (1.0 - w) + pk[i + 1] * w
    out = np.nan_to_num(out)  # points the mapping does not use may be NaN: zero them
    out = _level(out, names, sk.mapping)
    return Keypoints(names, out, grid, replace(sk.mapping, up="y"), grid_rate, dropped, N + raw.repeats)


def trajectory_from_keypoints(kp: Keypoints, body: Body | None = None, *, face_forward: bool = True,
                              partial: bool = False, path: str | os.PathLike[str] = "") -> KeypointTrajectory:
    """Keypoints already read, retargeted onto ``body`` (default body) as a trajectory, without fitting."""
    try:
        r = retarget_positions(kp.positions, kp.names, kp.times, kp.mapping, body, face_forward=face_forward,
                               partial=partial, dropped_frames=kp.dropped_frames)
    except IncompleteMappingError as exc:
        raise KeypointError(f"{path}: {str(exc).replace('partial=True, --partial', '--partial')}") from None
    except ValueError as exc:
        raise KeypointError(f"{path}: {exc}") from None
    g, pos = forward_kinematics(r.body, r.local, r.root_positions)
    return KeypointTrajectory(r.times, r.body.joints, r.local, g, pos, r.body, SuperMovement(()),
                              unknown_twist=r.unknown_twist, dropped_frames=r.dropped_frames, retargeted=r)


def read_keypoints(path: str | os.PathLike[str], skeleton: SkeletonArg = None, rate: float | None = None,
                   body: Body | None = None, *, face_forward: bool = True, partial: bool = False) -> KeypointTrajectory:
    """Read a 3D keypoint file and retarget it onto ``body`` as a trajectory, without fitting.

    What :func:`~motive.mocap.load_trajectory` returns for a BVH, with the
    points' limits on it (:class:`KeypointTrajectory`).

    Parameters
    ----------
    path : str or PathLike
        A ``.csv``, ``.txt``, ``.npy`` or ``.npz`` file (module docs).
    skeleton : str, path, mapping or preset, optional
        ``kinect-v1``, ``kinect-v2``, ``mediapipe-pose``, ``coco-17``,
        ``h36m-17``, or a mapping file / dict; default: detected from the
        header's names, the layout, or the number of points.
    rate : float, optional
        Frames per second: the file's frames are taken ``1/rate`` apart and
        its times ignored. Default: the file's times, resampled at their
        median rate.
    body : Body, optional
        Default :func:`motive.body.default_body`.
    face_forward, partial
        As :func:`~motive.mocap.retarget.retarget_positions`.

    Returns
    -------
    KeypointTrajectory

    Raises
    ------
    KeypointError
        One line naming the file and the line, column or point at fault.
    """
    body = default_body() if body is None else body
    kp = read_keypoint_positions(path, skeleton, rate, body=body, partial=partial)
    return trajectory_from_keypoints(kp, body, face_forward=face_forward, partial=partial, path=path)
