"""Fuzz motive's readers with mutated library (TOML) and BVH files.

Every case takes a valid file, mutates it (byte flips, truncation, deleted,
duplicated and swapped lines, huge, tiny and non-finite numbers, deep
nesting, odd strings, inserted bytes) and reads it through the public API:

* ``library``: :func:`motive.notation.read_paths` on the file (references to
  the other shipped files count as known), then every closed movement it
  defines is sampled on its body, every class is built for the classifier,
  and the entries are written back and read again (the same entries); then
  the file is loaded into an SQLite library that holds the shipped one (as
  ``motive db load``): a refused load must leave every row as it was, and
  the classifier must build from the library either way (``--no-store``
  skips this);
* ``bvh``: :func:`motive.mocap.read_bvh` (strict or lenient), then
  :func:`motive.mocap.forward_kinematics`; a short clip that maps onto the
  default body is retargeted and classified, as ``motive classify FILE.bvh``;
* ``keypoints``: :func:`motive.mocap.read_keypoints` on a mutated Kinect CSV,
  a whitespace table or a ``.npy`` array (and the first frames of MSR
  Action3D and UTKinect clips when the data is there), then classified.

A case passes when it ends in a motive error (NotationError, MovementError,
BodyError, BVHError, KeypointError) whose problems name the file, or in a correct result
(finite positions, a round trip exact but for round-off in what a body derives
from its offsets, :data:`ROUND_TRIP_RTOL`), within 2 s and 1 GB (peak traced
by ``tracemalloc``; see :data:`TIME_LIMIT`). Anything else is a finding: its input is saved to
``--out`` so it can be replayed with ``--replay FILE``.

Usage::

    python scripts/fuzz.py --cases 5000 --seed 1 --kind all   # library|bvh|keypoints|all
    python scripts/fuzz.py --replay fuzz-findings/library-17.toml

Times are CPU times (a case may take 2 s and 40 s per MB of its input), so
other work on the machine does not make findings; the report prints the
slowest cases.
"""

from __future__ import annotations

import argparse
import math
import collections
import random
import re
import sys
import tempfile
import time
import tracemalloc
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from motive.body import BodyError, default_body  # noqa: E402
from motive.movement import MovementError  # noqa: E402
from motive.notation import NotationError, dumps, read_paths, read_text  # noqa: E402

LIBRARY = ROOT / "library"
DATA = ROOT.parent / "shared" / "data"
#: CPU seconds one case may take, its store step apart: 2 s, and 40 s more per MB of input, a bound proportional
#: to the input. A library case reads its file twice and samples its movements: the shipped negatives.toml
#: (118 KB) takes 0.4 s of CPU, 2.4 s under tracemalloc (about 20 s per MB), and up to 4.4 s beside other work
#: on a 2-core machine: 40 s per MB. CPU time, not the wall clock, so that other work does not make findings;
#: a case that waits instead of working is caught by WALL_LIMIT.
TIME_LIMIT = 2.0
TIME_PER_MB = 40.0
WALL_LIMIT = 60.0  # wall-clock seconds of one case, whatever the load
STORE_TIME_LIMIT = 4.0  # CPU seconds of a library case's store step (the file read again, inserted, the classes built)
_STORE_SECONDS = [0.0]  # the last store step's time, kept apart from the case's
MEMORY_LIMIT = 1 << 30  # bytes per case

#: Values a number may be replaced by.
NUMBERS = ["1e308", "-1e308", "1.7976931348623157e308", "1e-310", "5e-324", "0", "-0.0", "nan", "inf", "-inf",
           "9" * 309, "-" + "9" * 309, "true", "false", "1e400", "0x7fffffffffffffff", "1_000_000", "3.5e6",
           "250000", '"1e308s"', '"1e-9ms"', '"45deg"', '"-0deg"', "[]", "{}", '"free"', "{range = [1e308, -1e308]}",
           "{choice = []}", "1979-05-27"]
#: Values a string may be replaced by.
STRINGS = ['"free"', '""', '"' + "x" * 1000 + '"', '"../x"', '"\\u0000"', '"right_elbbow"', '"45deg"', '"ease_in_out"',
           '"nope"', '"-x"', '"linear"', '"simple"', '"super"', "'''\n'''", '"\\ud800"', '"a\\nb"']
#: Bytes that matter to the formats.
SPECIAL = b"\x00[]{}\"'\n=#.,:-\r\t\\"
OPS = ("flip", "truncate", "delete_line", "duplicate_line", "swap_lines", "number", "nest", "insert", "string", "key",
       "frame_time", "one_line", "long_name")
#: Frame times a BVH file's ``Frame Time:`` may be replaced by: zero, subnormal, tiny, negative, huge, not a number.
FRAME_TIMES = ["0", "0.0", "-0.0", "1e-12", "1e-9", "5e-324", "1e-300", "-0.0333", "1e308", "nan", "inf", "1e-4", "0.0001"]
#: Name lengths around the store's column limits (200 for names, 500 for sources, 1,000 for joint lists) and far past them.
NAME_LENGTHS = [199, 200, 201, 499, 500, 501, 1000, 1001, 20000]
#: Characters a name may be given that look like a line break or space to Python's str methods.
ODD_NAME_CHARS = ["\n", "\u0085", "\u2028", "\u2029", "\u0000", "\t", "\u202e"]

_NUMBER = re.compile(rb"(?<![A-Za-z_0-9.])[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?![A-Za-z_0-9])")
_STRING = re.compile(rb'"[^"\n]*"')
_KEY = re.compile(rb"^\s*([A-Za-z_][A-Za-z0-9_.-]*)\s*=", re.M)


def mutate(data: bytes, draw: Callable[[int, int], int], kind: str = "library") -> tuple[bytes, list[str]]:
    """Apply one to three mutations to ``data``; ``draw(lo, hi)`` picks every choice (inclusive).

    ``draw`` is a random generator's ``randint`` in the script and a
    hypothesis draw in the test suite, so both explore the same mutations.
    Returns the mutated bytes and the names of the mutations applied.
    """
    done = []
    for _ in range(draw(1, 3)):
        op = OPS[draw(0, len(OPS) - 1)]
        data = _apply(op, data, draw, kind)
        done.append(op)
    return data, done


def _apply(op: str, data: bytes, draw: Callable[[int, int], int], kind: str) -> bytes:
    n = len(data)
    lines = data.split(b"\n")
    if op == "flip" and n:
        i = draw(0, n - 1)
        b = SPECIAL[draw(0, len(SPECIAL) - 1)] if draw(0, 1) else draw(0, 255)
        return data[:i] + bytes([b]) + data[i + 1:]
    if op == "truncate" and n:
        return data[: draw(0, n - 1)]
    if op == "delete_line" and len(lines) > 1:
        k = draw(0, len(lines) - 1)
        return b"\n".join(lines[:k] + lines[k + 1:])
    if op == "duplicate_line" and lines:
        k = draw(0, len(lines) - 1)
        return b"\n".join(lines[: k + 1] + lines[k:])
    if op == "swap_lines" and len(lines) > 1:
        a, b = draw(0, len(lines) - 1), draw(0, len(lines) - 1)
        lines[a], lines[b] = lines[b], lines[a]
        return b"\n".join(lines)
    if op == "number":
        hits = list(_NUMBER.finditer(data))
        if hits:
            m = hits[draw(0, len(hits) - 1)]
            pool = NUMBERS if kind == "library" else [x for x in NUMBERS if not x.startswith(("\"", "[", "{"))]
            return data[: m.start()] + pool[draw(0, len(pool) - 1)].encode() + data[m.end():]
    if op == "nest" and lines:
        depth = (2, 20, 33, 200, 600, 5000)[draw(0, 5)]
        k = draw(0, len(lines) - 1)
        line = lines[k]
        cut = line.find(b"=") + 1 if kind == "library" and b"=" in line else len(line)
        lines[k] = line[:cut] + b" " + b"[" * depth + b"1" + b"]" * depth
        return b"\n".join(lines)
    if op == "insert":
        i = draw(0, n)
        chunk = bytes(SPECIAL[draw(0, len(SPECIAL) - 1)] for _ in range(draw(1, 8)))
        return data[:i] + chunk + data[i:]
    if op == "string" and kind == "library":
        hits = list(_STRING.finditer(data))
        if hits:
            m = hits[draw(0, len(hits) - 1)]
            return data[: m.start()] + STRINGS[draw(0, len(STRINGS) - 1)].encode() + data[m.end():]
    if op == "key" and kind == "library":
        hits = list(_KEY.finditer(data))
        if len(hits) > 1:
            a, b = hits[draw(0, len(hits) - 1)], hits[draw(0, len(hits) - 1)]
            return data[: a.start(1)] + b.group(1) + data[a.end(1):]
    if op == "frame_time" and kind == "bvh":
        value = FRAME_TIMES[draw(0, len(FRAME_TIMES) - 1)].encode()
        return re.sub(rb"Frame Time:[^\n]*", b"Frame Time: " + value, data, count=1)
    if op == "one_line" and kind == "bvh":  # the motion rows (all, or from a random one on) joined onto one line
        head, sep, motion = data.partition(b"Frame Time:")
        rows = motion.split(b"\n")
        if sep and len(rows) > 2:
            k = draw(1, len(rows) - 1)
            return head + sep + b"\n".join(rows[:k]) + b"\n" + b" ".join(rows[k:])
    if op == "long_name":
        size = NAME_LENGTHS[draw(0, len(NAME_LENGTHS) - 1)]
        if kind == "bvh":  # a joint's name made long, odd, or the same as another joint's
            names = list(re.finditer(rb"(?:ROOT|JOINT)[ \t]+([^\s{]+)", data))
            if names:
                m = names[draw(0, len(names) - 1)]
                how = draw(0, 2)
                new = (b"J" * size if how == 0 else m.group(1) + ODD_NAME_CHARS[draw(0, len(ODD_NAME_CHARS) - 1)].encode().decode("unicode_escape").encode()
                       if how == 1 else names[draw(0, len(names) - 1)].group(1))
                return data[: m.start(1)] + new + data[m.end(1):]
        else:  # an entry's name, description or a string made long or odd
            hits = list(re.finditer(rb'^\[(\w+)\.([A-Za-z_0-9]+)\]', data, re.M)) if draw(0, 1) else list(_STRING.finditer(data))
            if hits:
                m = hits[draw(0, len(hits) - 1)]
                odd = ODD_NAME_CHARS[draw(0, len(ODD_NAME_CHARS) - 1)]
                if m.re is _STRING:
                    new = b'"' + (b"x" * size if draw(0, 1) else b"x" + odd.encode() + b"y") + b'"'
                    return data[: m.start()] + new + data[m.end():]
                new = b"n" * size if draw(0, 1) else b'"n' + odd.encode() + b'm"'
                return data[: m.start(2)] + new + data[m.end(2):]
    if op == "frame_time" and kind == "keypoints":  # a time cell made equal to, before or just after the last
        rows = data.split(b"\n")
        timed = [i for i, r in enumerate(rows[1:], 1) if r[:1].isdigit() and b"," in r]
        if len(timed) > 1:
            k = timed[draw(1, len(timed) - 1)]
            prev = float(rows[k - 1].split(b",")[0]) if rows[k - 1][:1].isdigit() else 0.0
            new = (prev, prev - 1.0, prev + 1e-9, prev + 1e-4, -prev, 1e308, float("nan"))[draw(0, 6)]
            rows[k] = repr(new).encode() + rows[k][rows[k].find(b","):]
            return b"\n".join(rows)
    if op == "one_line" and kind == "keypoints":  # rows (from a random one on) joined onto one line
        rows = data.split(b"\n")
        if len(rows) > 2:
            k = draw(1, len(rows) - 1)
            return b"\n".join(rows[:k]) + b"\n" + b" ".join(rows[k:])
    if op == "long_name" and kind == "keypoints":  # a header's column name made long or odd
        head, sep, rest = data.partition(b"\n")
        cols = head.split(b",")
        if sep and len(cols) > 1:
            c = draw(0, len(cols) - 1)
            odd = ODD_NAME_CHARS[draw(0, len(ODD_NAME_CHARS) - 1)].encode().decode("unicode_escape").encode("utf-8", "surrogatepass")
            cols[c] = (b"X" * NAME_LENGTHS[draw(0, len(NAME_LENGTHS) - 1)]) if draw(0, 1) else cols[c][:-1] + odd + cols[c][-1:]
            return b",".join(cols) + sep + rest
    if op == "key" and kind == "bvh":
        if draw(0, 2) == 0:  # a frame count the data does not back
            count = (b"0", b"1000000000000", b"200000000", b"99999999999999999999", b"-1", b"1e308")[draw(0, 5)]
            return re.sub(rb"Frames:[^\n]*", b"Frames: " + count, data, count=1)
        for word in (b"ROOT", b"JOINT", b"End Site", b"OFFSET", b"CHANNELS", b"MOTION", b"Frame Time:"):
            if word in data and draw(0, 2) == 0:
                return data.replace(word, (b"", word.lower(), word + b" 1e308", word + word)[draw(0, 3)], 1)
    return data


# ---------------------------------------------------------------------------
# checking one case


class Finding(Exception):
    """A case that did not end in a motive error or a correct result."""


@dataclass
class Library:
    """The shipped library files: seeds, and the names each file may refer to; ``store``, an SQLite library
    holding them that mutated files are loaded into (``None``: no store step)."""

    files: dict[str, bytes]
    known: dict[str, set[str]]
    store: object = None

    @classmethod
    def load(cls) -> "Library":
        files = {p.name: p.read_bytes() for p in sorted(LIBRARY.glob("*.toml"))}
        doc = read_paths([LIBRARY])
        from motive.recognition.classes import classes_from_document  # noqa: PLC0415 - imported once, not timed in a case

        classes_from_document(doc)
        known: dict[str, set[str]] = collections.defaultdict(set)
        for e in doc.entries:
            known[e.kind].add(e.name)
        return cls(files, dict(known))


def check_library(data: bytes, path: Path, lib: Library) -> str:
    """Read one mutated library file and check what comes back; returns the outcome, raises :class:`Finding`."""
    path.write_bytes(data)
    try:
        doc = read_paths([path], known=lib.known)
    except NotationError as exc:
        _check_problems(exc, path)
        return "NotationError"
    entries = list(doc.entries)
    bodies = {e.name: e.body for e in doc.bodies}
    from motive.kinematics import sample  # noqa: PLC0415

    outcome = "read"
    for e in doc.movements:
        if e.is_open or e.is_simple:
            continue
        body = bodies.get(e.body) if e.body else default_body()
        if body is None:  # a body stored elsewhere (the shipped body.toml): the default one has its joints
            body = default_body()
        try:
            tr = sample(e.movement, body, rate=10.0)
        except (MovementError, BodyError) as exc:
            if "sample:" not in str(exc) and "path" not in str(exc) and "no joint" not in str(exc):
                raise Finding(f"sampling {e.name}: {type(exc).__name__}: {exc}") from exc
            outcome = "sample refused"
            continue
        if not np.all(np.isfinite(tr.positions)):
            raise Finding(f"movement {e.name!r}: non-finite positions")
    if doc.classes:
        from motive.recognition.classes import classes_from_document  # noqa: PLC0415

        try:
            classes_from_document(doc, str(path))
        except NotationError as exc:
            _check_problems(exc, path)
            outcome = "class refused"
    text = dumps(entries)
    back = read_text(text, "<written>", check_refs=False)
    if not _same([e.to_dict() for e in back.entries], [e.to_dict() for e in entries]):
        raise Finding("written entries read back different")
    if lib.store is not None:
        outcome += ", " + _load_into_store(path, lib.store)
    return outcome


#: Relative difference allowed between a number written and the number read back. Numbers the file gives
#: come back exactly (they are written in their shortest round-trip form); what a body derives from them
#: does not always: a segment is kept as its length and direction and written as their product, so an
#: offset of ``[0.18, -0.03, 250000]`` comes back a few units in the last place off (``250000.00000006662``
#: against ``...665``), the same body to 1e-15.
ROUND_TRIP_RTOL = 1e-12


def _same(a, b) -> bool:
    """``a == b``, numbers within :data:`ROUND_TRIP_RTOL` of each other."""
    if isinstance(a, float) or isinstance(b, float):
        return (isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool)
                and not isinstance(b, bool) and math.isclose(a, b, rel_tol=ROUND_TRIP_RTOL, abs_tol=1e-300))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b


def _dump(store) -> list[str]:
    """Every row of an SQLite library, as SQL text (what a refused load must leave unchanged)."""
    import sqlite3  # noqa: PLC0415

    con = sqlite3.connect(store.url.split("///", 1)[1])
    try:
        return list(con.iterdump())
    finally:
        con.close()


def _load_into_store(path: Path, store) -> str:
    """``db load`` of one file: all or nothing, and the classifier still builds from the library (timed apart:
    :data:`STORE_TIME_LIMIT`)."""
    t0 = time.process_time()
    try:
        return _store_step(path, store)
    finally:
        _STORE_SECONDS[0] = time.process_time() - t0


def _store_step(path: Path, store) -> str:
    from motive.recognition import Recogniser  # noqa: PLC0415
    from motive.recognition.classes import load_classes  # noqa: PLC0415
    from motive.store import LibraryError  # noqa: PLC0415

    before = _dump(store)
    try:
        store.load([path])
        outcome = "stored"
    except (NotationError, LibraryError) as exc:
        if str(path) not in str(exc):
            raise Finding(f"refused load does not name the file: {str(exc)[:200]!r}") from exc
        if _dump(store) != before:
            raise Finding("a refused load changed the database")
        outcome = "store refused"
    try:
        Recogniser(load_classes(store))
    except (NotationError, LibraryError) as exc:
        raise Finding(f"classes of the library no longer build after the load: {str(exc)[:200]}") from exc
    return outcome


def _check_problems(exc: NotationError, path: Path) -> None:
    if not exc.problems:
        raise Finding("NotationError without problems")
    for p in exc.problems:
        if p.file not in (str(path), "<written>"):
            raise Finding(f"problem names file {p.file!r}, not {path}: {p}")
        if len(p.message) > 500 or "\n" in p.message and "'''" not in str(p):
            raise Finding(f"message of {len(p.message)} characters: {p.message[:200]!r}")


def check_bvh(data: bytes, path: Path, strict: bool) -> str:
    """Read one mutated BVH file and run forward kinematics; returns the outcome, raises :class:`Finding`."""
    from motive.mocap import BVHError, forward_kinematics, read_bvh  # noqa: PLC0415

    path.write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # lenient reading warns; the outcome is what counts
        try:
            bvh = read_bvh(path, strict=strict)
            _, pos = forward_kinematics(bvh)
        except BVHError as exc:
            if str(path) not in str(exc):
                raise Finding(f"BVHError without the file name: {exc}") from exc
            return "BVHError"
        except (MovementError, BodyError):
            return "motive error"
    if not np.all(np.isfinite(pos)):
        raise Finding("non-finite positions from forward kinematics")
    names = [j.name for j in bvh.joints]
    if len(set(names)) != len(names):
        raise Finding("duplicate joint names accepted")
    return _recognise_bvh(bvh, path)


#: Frames up to which a read BVH case is also retargeted and classified (what ``motive classify FILE.bvh`` does).
RECOGNISE_FRAMES = 400


def _recognise_bvh(bvh, path: Path) -> str:
    """Retarget a read clip that maps onto the default body and classify it; a motive error is an outcome."""
    from motive import classify  # noqa: PLC0415
    from motive.mocap import BVHError, IncompleteMappingError, trajectory_from_bvh  # noqa: PLC0415

    if not 2 <= len(bvh.motion) <= RECOGNISE_FRAMES:
        return "read"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            tr = trajectory_from_bvh(bvh)
        except (BVHError, IncompleteMappingError, MovementError, BodyError) as exc:
            if str(path) not in str(exc) and not isinstance(exc, IncompleteMappingError):
                raise Finding(f"{type(exc).__name__} without the file name: {exc}") from exc
            return "read, not retargeted"
        except ValueError as exc:
            if "skeleton" in str(exc) or "mapping" in str(exc):  # no preset matches the joint names
                return "read, not retargeted"
            raise
        try:
            classify(tr, explain=False)
        except (BVHError, MovementError, BodyError) as exc:
            if str(path) not in str(exc) and "frame time" not in str(exc):
                raise Finding(f"classify: {type(exc).__name__} without the file name: {exc}") from exc
            return "classify refused"
    return "classified"


def check_keypoints(data: bytes, path: Path) -> str:
    """Read one mutated keypoint file and classify it; returns the outcome, raises :class:`Finding`."""
    from motive import classify  # noqa: PLC0415
    from motive.mocap.keypoints import KeypointError, read_keypoints  # noqa: PLC0415

    path.write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # lost frames and resampling warn; the outcome is what counts
        try:
            tr = read_keypoints(path)
        except KeypointError as exc:
            msg = str(exc)
            if not msg.startswith(str(path)) or "\n" in msg:
                raise Finding(f"KeypointError not one line naming the file: {msg[:200]!r}") from exc
            return "KeypointError"
        if not (np.all(np.isfinite(tr.positions)) and np.all(np.isfinite(tr.local))):
            raise Finding("non-finite positions or orientations from a keypoint file")
        if len(tr.times) > 1 and not np.all(np.diff(tr.times) > 0):
            raise Finding("times that do not increase")
        if len(tr.times) > RECOGNISE_FRAMES:
            return "read"
        try:
            classify(tr, explain=False)
        except (MovementError, BodyError) as exc:
            raise Finding(f"classify: {type(exc).__name__}: {exc}") from exc
    return "classified"


# ---------------------------------------------------------------------------
# seeds


def keypoint_seeds() -> dict[str, bytes]:
    """Small valid keypoint files: a Kinect v1 CSV (times in ms), the same points as a whitespace table, as
    ``.npy`` and as ``.npz`` (stored and deflated, with ``joints`` names and ``times``), and the first frames
    of an MSR Action3D and a UTKinect clip when the data is there."""
    import io  # noqa: PLC0415

    from motive import axis, linear, quat, sample, simple, super_movement  # noqa: PLC0415
    from motive.mocap.presets import KEYPOINT_PRESETS  # noqa: PLC0415

    k1 = KEYPOINT_PRESETS["kinect-v1"]
    body = default_body()
    joint_of = {v[0]: k for k, v in k1.mapping.joints.items()}
    mv = super_movement({"right_shoulder": [simple(quat(2.8, axis(-1, 0, 0)), linear(), 1.0)],
                         "left_elbow": [simple(quat(1.2, axis(-1, 0, 0)), linear(), 0.8)]})
    times = np.arange(0.0, 1.5, 1 / 15)
    pos = sample(mv, body, times).positions
    pts = pos[:, [body.index(joint_of[n]) if n in joint_of else 0 for n in k1.names]]
    head = ",".join(["Timestamp"] + [f"{n}{a}" for n in k1.names for a in "XYZ"])
    rows = [",".join([f"{t * 1000:.1f}", *(f"{x:.4f}" for x in p.ravel())]) for t, p in zip(times, pts)]
    buf = io.BytesIO()
    np.save(buf, pts, allow_pickle=False)
    seeds = {"kinect.csv": ("\n".join([head, *rows]) + "\n").encode(),
             "rows.txt": ("# layout: rows\n" + "\n".join(" ".join(f"{x:.4f}" for x in p.ravel()) for p in pts) + "\n").encode(),
             "kinect.npy": buf.getvalue()}
    # .npz archives with point names and times, stored and deflated (the zip layer's own errors)
    for name, save in (("kinect.npz", np.savez), ("kinect-deflated.npz", np.savez_compressed)):
        zbuf = io.BytesIO()
        save(zbuf, positions=pts, joints=np.array(k1.names), times=times)
        seeds[name] = zbuf.getvalue()
    for folder, pattern, lines in (("msr-action3d", "a01_s01_e01_skeleton3D.txt", 20 * 30), ("utkinect", "joints_s01_e01.txt", 30)):
        f = DATA / folder / pattern
        if f.exists():
            seeds[f"{folder}.txt"] = b"\n".join(f.read_bytes().splitlines()[:lines]) + b"\n"
    return seeds


def bvh_seeds() -> dict[str, bytes]:
    """Small valid BVH files: one written here, and the first frames of captured clips when the data is there."""
    seeds = {"small.bvh": SMALL_BVH.encode(), "no-channels.bvh": b"HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n  CHANNELS 0\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n\n\n"}
    clips = sorted((DATA / "bandai-dev").glob("*.bvh"))[:3] + [DATA / "bvh-samples" / "cmu_01_01.bvh"]
    for p in clips:
        if p.exists():
            seeds[p.name] = _first_frames(p.read_bytes(), 30)
    return seeds


def _first_frames(data: bytes, frames: int) -> bytes:
    head, _, motion = data.partition(b"MOTION")
    lines = motion.splitlines()
    rows = [ln for ln in lines[3:] if ln.strip()][:frames]
    return head + b"MOTION\nFrames: " + str(len(rows)).encode() + b"\n" + lines[2] + b"\n" + b"\n".join(rows) + b"\n"


SMALL_BVH = """HIERARCHY
ROOT Hips
{
  OFFSET 1 2 3
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
  JOINT Leg
  {
    OFFSET 0 -10 0
    CHANNELS 1 Yrotation
  }
}
MOTION
Frames: 3
Frame Time: .0333333
0 90 0 10 20 30 1 2 3 4
1 91 2 11 21 31 4 5 6 5
2 92 4 12 22 32 7 8 9 6
"""


# ---------------------------------------------------------------------------
# the run


@dataclass
class Report:
    outcomes: collections.Counter = field(default_factory=collections.Counter)
    findings: list[tuple[str, str, list[str], str]] = field(default_factory=list)
    slowest: list[tuple[float, str]] = field(default_factory=list)
    peak: int = 0
    cases: int = 0


def run_case(kind: str, name: str, data: bytes, ops: list[str], tmp: Path, lib: Library | None, strict: bool,
             report: Report, trace: bool) -> bytes | None:
    """Run and record one case; returns its input when it is a finding."""
    path = tmp / ("case" + _suffix(kind, name))
    if trace:
        tracemalloc.start()
    t0, w0 = time.process_time(), time.perf_counter()
    try:
        if kind == "library":
            outcome = check_library(data, path, lib)  # type: ignore[arg-type]
        elif kind == "keypoints":
            outcome = check_keypoints(data, path)
        else:
            outcome = check_bvh(data, path, strict)
        problem = ""
    except Finding as exc:
        outcome, problem = "FINDING", str(exc)
    except Exception as exc:  # noqa: BLE001 - any other exception is what the fuzzer looks for
        outcome, problem = "FINDING", f"{type(exc).__name__}: {str(exc)[:300]}"
    elapsed, wall = time.process_time() - t0, time.perf_counter() - w0
    stored, _STORE_SECONDS[0] = _STORE_SECONDS[0], 0.0
    elapsed -= stored
    if stored > STORE_TIME_LIMIT:
        outcome, problem = "FINDING", "; ".join(x for x in (problem, f"its store step took {stored:.2f} s") if x)
    if trace:
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        report.peak = max(report.peak, peak)
        if peak > MEMORY_LIMIT:
            outcome, problem = "FINDING", f"peak memory {peak / 2**20:.0f} MiB"
    limit = TIME_LIMIT + TIME_PER_MB * len(data) / 1e6
    if elapsed > limit or wall > WALL_LIMIT:
        took = f"took {elapsed:.2f} s of CPU (at most {limit:.2f} s for {len(data):,} bytes), {wall:.2f} s of wall clock"
        outcome, problem = "FINDING", "; ".join(x for x in (problem, took) if x)
    report.cases += 1
    report.outcomes[f"{kind}: {outcome}"] += 1
    report.slowest = sorted(report.slowest + [(elapsed, f"{kind} {name} {'+'.join(ops)}")], reverse=True)[:5]
    if outcome == "FINDING":
        report.findings.append((kind, name, ops, problem))
        return data
    return None


def _suffix(kind: str, name: str) -> str:
    """The file suffix a case of ``kind`` made from seed ``name`` is written with."""
    return {"library": ".toml", "bvh": ".bvh"}.get(kind) or Path(name).suffix


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", type=int, default=2000, help="number of cases (default 2000)")
    ap.add_argument("--seed", type=int, default=0, help="random seed (default 0); the same seed gives the same cases")
    ap.add_argument("--kind", choices=("library", "bvh", "keypoints", "all"), default="all",
                    help="what to fuzz (default all: take turns)")
    ap.add_argument("--out", type=Path, default=Path("fuzz-findings"), help="folder for the inputs of findings (default fuzz-findings/)")
    ap.add_argument("--no-memory", action="store_true", help="do not trace memory (faster; no 1 GB check)")
    ap.add_argument("--no-store", action="store_true", help="do not load library cases into an SQLite library")
    ap.add_argument("--replay", type=Path, default=None,
                    help="run one saved input (.toml, .bvh, or a keypoint .csv/.txt/.npy) and print its outcome")
    ap.add_argument("--address-limit", type=int, default=3072, metavar="MiB",
                    help="cap this process's address space (default 3072 MiB), so that a case that allocates far "
                         "beyond the 1 GB limit fails with MemoryError (reported) instead of exhausting the machine; 0: no cap")
    args = ap.parse_args(argv)
    if args.cases < 1:
        ap.error("--cases must be >= 1")
    if args.address_limit > 0:
        import resource  # noqa: PLC0415 - POSIX only

        cap = args.address_limit << 20
        soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        resource.setrlimit(resource.RLIMIT_AS, (cap if hard == resource.RLIM_INFINITY else min(cap, hard), hard))
    from tqdm import tqdm  # noqa: PLC0415

    lib = Library.load()
    store_dir = tempfile.TemporaryDirectory(prefix="motive-fuzz-store-")
    if not args.no_store and args.kind in ("library", "all"):
        from motive.store import Library as Store  # noqa: PLC0415

        lib.store = Store(f"sqlite:///{Path(store_dir.name) / 'library.db'}", create=True)
        lib.store.load([LIBRARY])  # type: ignore[attr-defined]
    from motive.recognition import default_recogniser  # noqa: PLC0415 - built once here, not in the first case's time

    default_recogniser()
    bseeds = bvh_seeds()
    kseeds = keypoint_seeds()
    report = Report()
    with tempfile.TemporaryDirectory(prefix="motive-fuzz-") as td:
        tmp = Path(td)
        if args.replay is not None:
            suffix = args.replay.suffix.lower()
            kind = {".bvh": "bvh", ".toml": "library"}.get(suffix, "keypoints")
            run_case(kind, args.replay.name, args.replay.read_bytes(), ["replay"], tmp, lib, True, report, not args.no_memory)
            print(report.outcomes.most_common(1)[0][0], *(f[3] for f in report.findings))
            return 1 if report.findings else 0
        rng = random.Random(args.seed)
        kinds = ("library", "bvh", "keypoints") if args.kind == "all" else (args.kind,)
        t0 = time.perf_counter()
        for i in tqdm(range(args.cases), desc="fuzz", unit="case", file=sys.stderr):
            kind = kinds[i % len(kinds)]
            seeds = {"library": lib.files, "bvh": bseeds, "keypoints": kseeds}[kind]
            name = sorted(seeds)[rng.randrange(len(seeds))]
            data, ops = mutate(seeds[name], rng.randint, kind)
            bad = run_case(kind, name, data, ops, tmp, lib, rng.random() < 0.7, report, not args.no_memory)
            if bad is not None:
                args.out.mkdir(parents=True, exist_ok=True)
                (args.out / f"{kind}-{i}{_suffix(kind, name)}").write_bytes(bad)
        wall = time.perf_counter() - t0
    print(f"\n{report.cases} cases in {wall:.0f} s (seed {args.seed}, kind {args.kind}); outcomes:")
    for k, v in sorted(report.outcomes.items()):
        print(f"  {k:32s} {v:6d}")
    if not args.no_memory:
        print(f"peak traced memory of one case: {report.peak / 2**20:.1f} MiB (limit {MEMORY_LIMIT / 2**20:.0f} MiB)")
    print("slowest cases: " + "; ".join(f"{t:.2f} s {n}" for t, n in report.slowest))
    if report.findings:
        print(f"{len(report.findings)} findings (inputs in {args.out}/):")
        for kind, name, ops, problem in report.findings[:30]:
            print(f"  {kind} {name} [{'+'.join(ops)}]: {problem}")
        return 1
    print("no findings")
    return 0


if __name__ == "__main__":
    sys.exit(main())
