#!/usr/bin/env python3
"""Evaluate motive's classes on labelled captured data, one dataset or all of them.

A dataset is given either as a folder with ``labels.csv`` (columns ``file,
label``; the label one of the six raise/wave classes or ``none``; more
columns, e.g. ``style``, are kept for the report), or by a *dataset
description* (``--dataset NAME``: ``scripts/datasets/NAME.toml``, or a path
to such a file), which says

* where the files are: ``folder`` (relative to ``--data``, default
  ``../shared/data`` beside the repository) and ``glob``;
* how a file's label is found (``[labels] from =``): ``"csv"`` (a
  ``file`` of the folder with columns ``file`` and ``column``), ``"regex"``
  (``pattern`` on the file name, with a group ``label``; other named groups
  are kept, e.g. ``subject``) or ``"segments"`` (UTKinect's
  ``actionLabel.txt``: a recording's name, then lines ``action: START END``
  in video frames at ``frame_rate`` Hz; each file is a whole *recording*);
* the reader options (``[reader] skeleton``, ``rate``) for keypoint files
  (``motive.mocap.read_keypoints``); a BVH is read with
  ``motive.mocap.load_trajectory``;
* ``[classes]``: the motive class each label means, ``"none"`` (none of
  the gesture classes), or a list of acceptable classes (a one-hand wave
  whose hand the data does not tell); ``[names]`` optionally names labels.

Every clip (a file, or a labelled segment cut out of a recording) is
retargeted onto the default body and classified from its trajectory with
the shipped library's classes (``Recogniser.classify_many``, :data:`BATCH`
clips a worker at a time). The prediction is the top-ranked of the
*candidate* classes, the union of the classes every shipped description maps
to (so that a dataset is never scored on a friendlier subset), or ``none``
when none of them matched. A folder with ``labels.csv`` keeps the six
raise/wave classes as candidates. Nothing is trained on the labels.

For each dataset it prints a confusion matrix (rows: labels, columns: the
candidates), per-class precision and recall, the accuracy, the top
confusions and the misclassified clips. For recordings it also spots: the
recogniser's ``find`` over each whole recording for the candidates, and a
found span *matches* a labelled segment when over half of the span lies
inside the segment and the segment's classes hold the span's class
(:func:`match_segments`); per mapped class the precision (found spans that
match / found) and the recall (segments matched / segments), and the false
gesture spans per minute over the *rest* (the time outside every segment of
a mapped class): a candidate's span with over half of it there.

``--all`` runs every description of ``scripts/datasets`` and prints one row
per dataset; ``--json`` prints the reports, ``--compare BEFORE.json`` the
change of each headline figure against a saved ``--all --json`` (or one
dataset's ``--json``), flagging a dataset that got worse.

    .venv/bin/python scripts/evaluate.py ../shared/data/bandai-dev [--jsonl out.jsonl] [--workers N] [--json]
    .venv/bin/python scripts/evaluate.py --dataset msr-action3d [--data ROOT] [--limit N]
    .venv/bin/python scripts/evaluate.py --all [--json > now.json] [--compare before.json]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import re
import sys
import time
import tomllib
from collections import Counter, defaultdict
from dataclasses import dataclass, field, replace
from multiprocessing import get_context
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _recognise import predicted as top  # noqa: E402  (the top-ranked candidate, as every evaluation script reads it)

from motive._text import count_of, plural  # noqa: E402

GESTURES = ("raise_right_hand", "raise_left_hand", "raise_both_hands", "wave_right_hand", "wave_left_hand", "wave_both_hands")
LABELS = GESTURES + ("none",)
#: Clips a worker reads and classifies together.
BATCH = 16
HERE = Path(__file__).resolve().parent
#: The shipped dataset descriptions.
DATASETS = HERE / "datasets"
#: Default root of the descriptions' folders: ``$MOTIVE_SHARED_DATA``, else ``../shared/data`` beside the repository.
DATA = Path(os.environ.get("MOTIVE_SHARED_DATA") or HERE.parent.parent / "shared" / "data")
#: Over this share of a found span inside a segment (or inside the rest), it is there.
OVER = 0.5

_CLASSIFIER = None


# ------------------------------------------------------------------------------------------ descriptions

@dataclass(frozen=True)
class Description:
    """A labelled dataset: where its files are, how they are labelled and read, what each label means.

    ``classes`` maps each label to its acceptable classes (``("none",)`` for
    none of the gestures); ``candidates`` are the classes the top prediction
    is taken from.
    """

    name: str
    source: str
    folder: str
    glob: str
    labels_from: str
    labels: dict[str, Any]
    classes: dict[str, tuple[str, ...]]
    candidates: tuple[str, ...]
    reader: dict[str, Any] = field(default_factory=dict)
    names: dict[str, str] = field(default_factory=dict)
    by: str = "style"

    def target(self, label: str) -> str:
        """The key of a label's acceptable classes (``a|b`` for a set), for per-class figures."""
        return "|".join(self.classes[label])

    def title(self, label: str) -> str:
        return f"{label} {self.names[label]}" if label in self.names else label


_TOP_KEYS = ("name", "folder", "glob", "by", "labels", "reader", "classes", "names")
_LABEL_KEYS = {"csv": ("from", "file", "column", "file_column"), "regex": ("from", "pattern"),
               "segments": ("from", "file", "frame_rate")}
_READER_KEYS = ("skeleton", "rate")


def _bad(path: Path, key: str, why: str) -> SystemExit:
    return SystemExit(f"evaluate: {path}: {key}: {why}")


def _str(path: Path, data: dict, key: str, where: str = "") -> str:
    v = data.get(key)
    if not isinstance(v, str) or not v:
        got = "missing" if v is None else f"{v!r} is not a non-empty string"
        raise _bad(path, where + key, f"{got}; give {key} = \"...\"")
    return v


def _known_classes() -> tuple[str, ...]:
    from motive.recognition import default_recogniser

    return tuple(default_recogniser().classes.classes)


def load_description(path: str | os.PathLike[str], known: tuple[str, ...] | None = None,
                     union: tuple[str, ...] | None = None) -> Description:
    """Read a dataset description (module docs); a bad one raises ``SystemExit`` naming the file and key.

    ``known``: the class names a ``[classes]`` value may name (default: the
    shipped library's); ``union``: the candidates (default: this
    description's own mapped classes).
    """
    from motive._text import did_you_mean

    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise SystemExit(f"evaluate: {p}: cannot read the dataset description: {exc.strerror or exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise SystemExit(f"evaluate: {p}: not TOML: {exc}") from None
    for k in data:
        if k not in _TOP_KEYS:
            raise _bad(p, k, f"unknown key{did_you_mean(k, _TOP_KEYS)}; a description has {', '.join(_TOP_KEYS)}")
    name, folder, glob = _str(p, data, "name"), _str(p, data, "folder"), _str(p, data, "glob")
    lab = data.get("labels")
    if not isinstance(lab, dict):
        raise _bad(p, "labels", "missing table; give [labels] with from = \"csv\", \"regex\" or \"segments\"")
    how = lab.get("from")
    if how not in _LABEL_KEYS:
        raise _bad(p, "labels.from", f"{how!r} is not one of {', '.join(_LABEL_KEYS)}{did_you_mean(how, tuple(_LABEL_KEYS))}")
    for k in lab:
        if k not in _LABEL_KEYS[how]:
            raise _bad(p, f"labels.{k}", f"unknown key for from = {how!r}{did_you_mean(k, _LABEL_KEYS[how])}; "
                                         f"it takes {', '.join(_LABEL_KEYS[how])}")
    labels: dict[str, Any] = {"from": how}
    if how == "csv":
        labels["file"] = _str(p, lab, "file", "labels.")
        labels["column"] = _str(p, lab, "column", "labels.")
        labels["file_column"] = lab.get("file_column", "file")
    elif how == "regex":
        pat = _str(p, lab, "pattern", "labels.")
        try:
            rx = re.compile(pat)
        except re.error as exc:
            raise _bad(p, "labels.pattern", f"not a regular expression: {exc}") from None
        if "label" not in rx.groupindex:
            raise _bad(p, "labels.pattern", "has no group (?P<label>...) for the label")
        labels["pattern"] = rx
    else:
        labels["file"] = _str(p, lab, "file", "labels.")
        fr = lab.get("frame_rate")
        if isinstance(fr, bool) or not isinstance(fr, (int, float)) or not fr > 0:
            raise _bad(p, "labels.frame_rate", f"{fr!r} is not a positive number of video frames a second")
        labels["frame_rate"] = float(fr)
    reader = data.get("reader", {})
    if not isinstance(reader, dict):
        raise _bad(p, "reader", "is not a table; give [reader] with skeleton = \"...\" and rate = HZ")
    for k in reader:
        if k not in _READER_KEYS:
            raise _bad(p, f"reader.{k}", f"unknown key{did_you_mean(k, _READER_KEYS)}; it takes {', '.join(_READER_KEYS)}")
    if "rate" in reader and (isinstance(reader["rate"], bool) or not isinstance(reader["rate"], (int, float))
                             or not reader["rate"] > 0):
        raise _bad(p, "reader.rate", f"{reader['rate']!r} is not a positive number of frames a second")
    cls = data.get("classes")
    if not isinstance(cls, dict) or not cls:
        raise _bad(p, "classes", "missing or empty; give [classes] with label = \"class\", \"none\" or [\"class\", ...]")
    known = _known_classes() if known is None else known
    classes: dict[str, tuple[str, ...]] = {}
    for label, v in cls.items():
        vs = [v] if isinstance(v, str) else v
        if not isinstance(vs, list) or not vs or not all(isinstance(x, str) for x in vs):
            raise _bad(p, f"classes.{label}", f"{v!r} is not a class name, \"none\" or a list of class names")
        for x in vs:
            if x != "none" and x not in known:
                raise _bad(p, f"classes.{label}", f"unknown class {x!r}{did_you_mean(x, known)}; "
                                                  "`motive list --kind class` lists them")
        if "none" in vs and len(vs) > 1:
            raise _bad(p, f"classes.{label}", "\"none\" cannot be one of several classes")
        classes[str(label)] = tuple(vs)
    names = data.get("names", {})
    if not isinstance(names, dict) or not all(isinstance(v, str) for v in names.values()):
        raise _bad(p, "names", "is not a table of label = \"name\"")
    for k in names:
        if k not in classes:
            raise _bad(p, f"names.{k}", f"names a label that [classes] does not map{did_you_mean(k, tuple(classes))}")
    by = data.get("by", "style")
    if not isinstance(by, str):
        raise _bad(p, "by", f"{by!r} is not a column or group name")
    if "by" in data:  # given: it must name what the labels give (a CSV's columns are checked when it is read)
        groups = {"regex": tuple(labels["pattern"].groupindex) if how == "regex" else (),
                  "segments": ("subject", "recording")}.get(how)
        if groups is not None and by not in groups:
            raise _bad(p, "by", f"{by!r} is not a group the labels give{did_you_mean(by, groups)}; "
                                f"they give {', '.join(groups) or 'none'}")
        labels["by"] = by
    own = mapped(classes)
    return Description(name, str(p), folder, glob, how, labels, classes,
                       tuple(union) if union is not None else own, dict(reader), dict(names), by)


def mapped(classes: dict[str, tuple[str, ...]]) -> tuple[str, ...]:
    """The classes (not ``none``) a ``[classes]`` table maps to, in first-mention order."""
    return tuple(dict.fromkeys(c for vs in classes.values() for c in vs if c != "none"))


def shipped_descriptions(folder: Path = DATASETS) -> list[Description]:
    """Every description of ``folder``, each with the union of all their mapped classes as candidates."""
    paths = sorted(folder.glob("*.toml"))
    if not paths:
        raise SystemExit(f"evaluate: {folder} holds no dataset description (*.toml)")
    known = _known_classes()
    descs = [load_description(x, known) for x in paths]
    union = tuple(dict.fromkeys(c for d in descs for c in d.candidates))
    return [replace(d, candidates=union) for d in descs]


def find_description(which: str) -> Description:
    """``--dataset``: a shipped description's name or a path; candidates: the union with the shipped ones."""
    from motive._text import did_you_mean

    shipped = shipped_descriptions()
    by_name = {d.name: d for d in shipped}
    if which in by_name:
        return by_name[which]
    p = Path(which)
    if p.suffix.lower() != ".toml" or not p.is_file():
        raise SystemExit(f"evaluate: no dataset description {which!r}{did_you_mean(which, tuple(by_name))}: give one of "
                         f"{', '.join(by_name)} or a .toml file")
    d = load_description(p)
    return replace(d, candidates=tuple(dict.fromkeys(shipped[0].candidates + d.candidates)))


# ------------------------------------------------------------------------------------------ labels

@dataclass
class Segment:
    """A labelled stretch of a recording, seconds from the recording's first frame (``end`` may be where the
    next one begins, when the label gave none)."""

    label: str
    start: float
    end: float
    frames: tuple[float, float]


def parse_segments(text: str, source: str = "actionLabel.txt") -> dict[str, list[tuple[str, float, float]]]:
    """UTKinect's ``actionLabel.txt``: recording name -> ``[(action, start_frame, end_frame)]`` (NaN when missing).

    A recording's name is a line of its own (``s01_e01``); an action line is
    ``action: START END`` (``END`` or both may be missing or ``NaN``).
    A malformed line raises ``SystemExit`` naming the line.
    """
    out: dict[str, list[tuple[str, float, float]]] = {}
    current = None
    for ln, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if ":" not in line:
            current = line
            if current in out:
                raise SystemExit(f"evaluate: {source}:{ln}: recording {current!r} listed twice")
            out[current] = []
            continue
        if current is None:
            raise SystemExit(f"evaluate: {source}:{ln}: an action before any recording name")
        action, _, rest = line.partition(":")
        nums = rest.split()
        if not action.strip() or len(nums) > 2:
            raise SystemExit(f"evaluate: {source}:{ln}: expected 'action: START END', got {line!r}")
        try:
            vals = [float(x) for x in nums] + [math.nan] * (2 - len(nums))
        except ValueError:
            raise SystemExit(f"evaluate: {source}:{ln}: frame numbers must be numbers or NaN, got {rest.strip()!r}") from None
        out[current].append((action.strip(), vals[0], vals[1]))
    return out


def segments_of(listed: list[tuple[str, float, float]], first_frame: float, frame_rate: float,
                duration: float) -> tuple[list[Segment], list[str]]:
    """A recording's segments in seconds from its first frame, and notes on the ones left out.

    A segment without a start is left out (its time is unknown); one without
    an end ends where the next listed segment begins, or with the recording.
    """
    segs, notes = [], []
    for k, (label, a, b) in enumerate(listed):
        if math.isnan(a):
            notes.append(f"{label}: no frame range, left out")
            continue
        if math.isnan(b):
            later = [s for _, s, _ in listed[k + 1:] if not math.isnan(s) and s > a]
            end = (min(later) - first_frame) / frame_rate if later else duration
            notes.append(f"{label}: no end frame, taken to end at {end:.1f} s")
        else:
            end = (b - first_frame) / frame_rate
        start = (a - first_frame) / frame_rate
        segs.append(Segment(label, max(0.0, start), min(duration, end), (a, b)))
    return segs, notes


def _first_frame(path: str) -> float:
    """The frame number of a UTKinect file's first row that holds a skeleton (where the reader's time 0 is)."""
    import numpy as np

    vals = np.loadtxt(path, ndmin=2)
    held = np.all(np.isfinite(vals[:, 1:]), axis=1) & np.any(vals[:, 1:] != 0, axis=1)
    return float(vals[np.flatnonzero(held)[0], 0]) if held.any() else float(vals[0, 0])


def read_items(desc: Description, root: Path) -> list[dict]:
    """The dataset's items: ``{"path", "label", ...}`` per clip, or ``{"path", "listed": [...]}`` per recording."""
    from motive._text import did_you_mean

    folder = root / desc.folder
    if not folder.is_dir():
        raise SystemExit(f"evaluate: {desc.source}: folder: {folder} does not exist; give --data ROOT (the folder "
                         f"holding {desc.folder})")
    files = sorted(folder.glob(desc.glob))
    if not files:
        raise SystemExit(f"evaluate: {desc.source}: glob: {desc.glob!r} matches no file in {folder}")
    items: list[dict] = []

    def check(label: str, where: str) -> str:
        if label not in desc.classes:
            raise SystemExit(f"evaluate: {where}: label {label!r} is not in [classes] of {desc.source}"
                             f"{did_you_mean(label, tuple(desc.classes))}")
        return label

    if desc.labels_from == "csv":
        path = folder / desc.labels["file"]
        if not path.is_file():
            raise SystemExit(f"evaluate: {desc.source}: labels.file: {path} does not exist")
        with path.open(newline="") as fh:
            reader = csv.DictReader(fh)
            need = {desc.labels["file_column"], desc.labels["column"]}
            missing = need - set(reader.fieldnames or [])
            if missing:
                raise SystemExit(f"evaluate: {path}:1: missing {plural('column', len(missing))} {', '.join(sorted(missing))}; found {reader.fieldnames}")
            given = desc.labels.get("by")
            if given is not None and given not in (reader.fieldnames or []):
                from motive._text import did_you_mean

                raise SystemExit(f"evaluate: {desc.source}: by: {given!r} is not a column of {path}"
                                 f"{did_you_mean(given, reader.fieldnames or [])}")
            listed = {}
            for line, row in enumerate(reader, start=2):
                listed[row[desc.labels["file_column"]]] = (line, row)
        for f in files:
            if f.name not in listed:
                continue  # a file the labels do not list is not part of the dataset
            line, row = listed[f.name]
            items.append({**row, "path": str(f), "label": check(row[desc.labels["column"]], f"{path}:{line}")})
    elif desc.labels_from == "regex":
        rx = desc.labels["pattern"]
        for f in files:
            m = rx.match(f.name)
            if m is None:
                raise SystemExit(f"evaluate: {f}: the file name does not match labels.pattern of {desc.source}")
            groups = {k: v for k, v in m.groupdict().items() if v is not None}
            items.append({**groups, "path": str(f), "label": check(groups["label"], str(f))})
    else:
        path = folder / desc.labels["file"]
        if not path.is_file():
            raise SystemExit(f"evaluate: {desc.source}: labels.file: {path} does not exist")
        table = parse_segments(path.read_text(encoding="utf-8"), str(path))
        for f in files:
            key = next((k for k in table if k in f.stem), None)
            if key is None:
                raise SystemExit(f"evaluate: {path}: no segments for {f.name} (a line naming {f.stem.split('_', 1)[-1]!r})")
            for a, _, _ in table[key]:
                check(a, f"{path} ({key})")
            m = re.search(r"s(\d+)", key)
            items.append({"path": str(f), "recording": key, "subject": m.group(0) if m else key, "listed": table[key]})
    if not items:
        raise SystemExit(f"evaluate: {desc.source}: no labelled file in {folder}")
    return items


def read_labels(folder: Path) -> list[dict]:
    """A folder's ``labels.csv`` (columns ``file, label``, the label one of :data:`LABELS`), as clips."""
    path = folder / "labels.csv"
    if not path.is_file():
        raise SystemExit(f"evaluate: {path} does not exist (a CSV with columns file, label)")
    rows = []
    with path.open(newline="") as fh:
        reader = csv.DictReader(fh)
        missing = {"file", "label"} - set(reader.fieldnames or [])
        if missing:
            raise SystemExit(f"evaluate: {path}:1: missing {plural('column', len(missing))} {', '.join(sorted(missing))}; found {reader.fieldnames}")
        for line, row in enumerate(reader, start=2):
            if row["label"] not in LABELS:
                raise SystemExit(f"evaluate: {path}:{line}: unknown label {row['label']!r}; expected one of {', '.join(LABELS)}")
            clip = folder / row["file"]
            if not clip.is_file():
                raise SystemExit(f"evaluate: {path}:{line}: no such clip {clip}")
            rows.append({**row, "path": str(clip)})
    if not rows:
        raise SystemExit(f"evaluate: {path} lists no clips")
    return rows


def folder_description(folder: Path) -> Description:
    """What a folder with ``labels.csv`` means: its ``label`` column, the six raise/wave classes as candidates."""
    return Description(folder.name, str(folder / "labels.csv"), str(folder), "*", "csv",
                       {"file": "labels.csv", "column": "label", "file_column": "file"},
                       {c: (c,) for c in LABELS}, GESTURES)


# ------------------------------------------------------------------------------------------ workers

def _init_worker() -> None:
    global _CLASSIFIER
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    from motive.recognition import default_recogniser

    _CLASSIFIER = default_recogniser()


def _row(path: str, ranked: list[str], frames: int | None, read: float, classify: float, error: str | None,
         candidates: tuple[str, ...] = GESTURES) -> dict:
    return {"file": Path(path).name, "predicted": top(ranked, candidates), "ranked": ranked, "frames": frames,
            "seconds_read": read, "seconds_classify": classify, "error": error}


def read_clip(path: str, reader: dict | None = None):  # noqa: ANN201 - a Trajectory
    """A file's trajectory: a BVH by ``load_trajectory`` (lenient, no fitting), keypoints by ``read_keypoints``."""
    import warnings

    from motive.mocap import keypoint_kind, load_trajectory, read_keypoints

    if keypoint_kind(path) == "keypoints":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # dropped frames: the data's, counted on the trajectory
            return read_keypoints(path, skeleton=(reader or {}).get("skeleton"), rate=(reader or {}).get("rate"))
    return load_trajectory(path)


def _classify_all(trajs: list, keys: list, out: dict, names: list[str], read: list[float],
                  candidates: tuple[str, ...]) -> None:
    t0 = time.perf_counter()
    try:
        results = _CLASSIFIER.classify_many(trajs, explain=False)
    except Exception:  # noqa: BLE001 - find the clip at fault: one at a time
        results = None
    share = (time.perf_counter() - t0) / max(1, len(trajs))
    for j, (k, traj) in enumerate(zip(keys, trajs)):
        if results is not None:
            out[k] = _row(names[j], results[j].names, len(traj.times), read[j], share, None, candidates)
            continue
        t1 = time.perf_counter()
        try:
            ranked = _CLASSIFIER.classify(traj, explain=False).names
            out[k] = _row(names[j], ranked, len(traj.times), read[j], time.perf_counter() - t1, None, candidates)
        except Exception as exc:  # noqa: BLE001
            out[k] = _row(names[j], [], len(traj.times), read[j], time.perf_counter() - t1,
                          f"{type(exc).__name__}: {exc}", candidates)


def classify_clips(paths: list[str], reader: dict | None = None, candidates: tuple[str, ...] = GESTURES) -> list[dict]:
    """Read clips and classify them from their trajectories, together (``classify_many``: the same results as
    one at a time, the detectors' per-sample work done on all at once); never raises (errors are per clip)."""
    out: dict[int, dict] = {}
    trajs, read, ks, names = [], [], [], []
    for k, path in enumerate(paths):
        t0 = time.perf_counter()
        try:
            trajs.append(read_clip(path, reader))
            read.append(time.perf_counter() - t0)
            ks.append(k)
            names.append(path)
        except Exception as exc:  # a broken clip is a result, not a crash of the whole run
            out[k] = _row(path, [], None, time.perf_counter() - t0, 0.0, f"{type(exc).__name__}: {exc}", candidates)
    _classify_all(trajs, ks, out, names, read, candidates)
    return [out[k] for k in range(len(paths))]


def classify_clip(path: str) -> dict:
    """Read and classify one clip from its trajectory; never raises (errors are reported per clip)."""
    return classify_clips([path])[0]


def cut(traj, start: float, end: float):  # noqa: ANN001, ANN201 - Trajectory in and out
    """The frames of ``traj`` from ``start`` to ``end`` seconds, as a trajectory of their own (times from 0)."""
    import numpy as np

    i, j = np.searchsorted(traj.times, [start, end], side="left")
    j = max(j, i + 2)
    sl = slice(int(i), int(j))
    t = traj.times[sl] - traj.times[sl][0]
    more = {}
    r = getattr(traj, "retargeted", None)
    if r is not None:
        more["retargeted"] = replace(r, times=t, local=r.local[sl], root_positions=r.root_positions[sl],
                                     capture_positions=r.capture_positions[sl])
    return replace(traj, times=t, local=traj.local[sl], orientations=traj.orientations[sl],
                   positions=traj.positions[sl], **more)


def spot_recording(job: tuple[str, list, dict, tuple[str, ...], float]) -> dict:
    """One recording: its labelled segments classified as clips, and ``find`` over the whole; never raises."""
    path, listed, reader, candidates, frame_rate = job
    t0 = time.perf_counter()
    try:
        traj = read_clip(path, reader)
        duration = float(traj.times[-1])
        segs, notes = segments_of(listed, _first_frame(path), frame_rate, duration)
        read = time.perf_counter() - t0
        clips = [cut(traj, s.start, s.end) for s in segs]
        out: dict[int, dict] = {}
        names = [f"{Path(path).stem}:{s.label}@{s.frames[0]:g}" for s in segs]
        _classify_all(clips, list(range(len(segs))), out, names, [read / max(1, len(segs))] * len(segs), candidates)
        t1 = time.perf_counter()
        found = [{"name": s.name.split(" ")[0], "start": float(s.start), "end": float(s.end),
                  "probability": float(s.probability)}
                 for s in _CLASSIFIER.find(traj, names=list(candidates)) if s.name.split(" ")[0] in candidates]
        rows = [{**out[k], "label": s.label, "start": s.start, "end": s.end} for k, s in enumerate(segs)]
        return {"path": path, "duration": duration, "segments": [vars(s) for s in segs], "rows": rows, "found": found,
                "notes": notes, "seconds_find": time.perf_counter() - t1, "error": None}
    except Exception as exc:  # noqa: BLE001 - reported per recording
        return {"path": path, "duration": 0.0, "segments": [], "rows": [], "found": [], "notes": [],
                "seconds_find": 0.0, "error": f"{type(exc).__name__}: {exc}"}


def _clip_batch(job: tuple[list[str], dict, tuple[str, ...]]) -> list[dict]:
    return classify_clips(*job)


# ------------------------------------------------------------------------------------------ spotting

def _overlap(a0: float, a1: float, b0: float, b1: float) -> float:
    return max(0.0, min(a1, b1) - max(a0, b0))


def match_segments(segments: list[dict], found: list[dict], classes: dict[str, tuple[str, ...]]) -> list[int | None]:
    """For each found span, the index of the segment it matches, or ``None``.

    A span matches a segment whose classes (``classes[label]``) hold the
    span's class and which holds over :data:`OVER` of the span's time (the
    one holding most, when two do). Several spans may match one segment
    (a repeated gesture reported in parts): they are right, and counted as
    fragments.
    """
    out: list[int | None] = []
    for f in found:
        dur = max(f["end"] - f["start"], 1e-9)
        best, share = None, OVER
        for i, s in enumerate(segments):
            if f["name"] not in classes.get(s["label"], ()):
                continue
            o = _overlap(f["start"], f["end"], s["start"], s["end"]) / dur
            if o > share:
                best, share = i, o
        out.append(best)
    return out


def rest_share(span: dict, gestures: list[dict]) -> float:
    """The share of ``span``'s time outside every segment of ``gestures`` (merged: no time counted twice)."""
    dur = max(span["end"] - span["start"], 1e-9)
    inside, last = 0.0, span["start"]
    for s in sorted(gestures, key=lambda s: s["start"]):
        a, b = max(s["start"], last), min(s["end"], span["end"])
        if b > a:
            inside += b - a
            last = b
    return 1.0 - inside / dur


def covered(segments: list[dict]) -> float:
    """Seconds covered by the union of ``segments``."""
    total, last = 0.0, -math.inf
    for s in sorted(segments, key=lambda s: s["start"]):
        a = max(s["start"], last)
        if s["end"] > a:
            total += s["end"] - a
            last = s["end"]
    return total


def spotting(recordings: list[dict], desc: Description) -> dict:
    """Spotting figures over recordings (``segments``, ``found``, ``duration``): per mapped class, and the rest."""
    targets = {desc.target(l): desc.classes[l] for l in desc.classes if desc.classes[l] != ("none",)}
    per = {k: {"segments": 0, "found": 0, "matched_spans": 0, "segments_found": 0} for k in targets}
    false_total, rest_seconds, per_recording, false_classes = 0, 0.0, {}, Counter()
    for rec in recordings:
        segs = rec["segments"]
        gesture_segs = [s for s in segs if desc.classes[s["label"]] != ("none",)]
        for s in gesture_segs:
            per[desc.target(s["label"])]["segments"] += 1
        m = match_segments(segs, rec["found"], desc.classes)
        rec["matches"] = m
        hit = {i for i in m if i is not None}
        for i in hit:
            per[desc.target(segs[i]["label"])]["segments_found"] += 1
        false_here = 0
        for f, i in zip(rec["found"], m):
            k = next((k for k, cs in targets.items() if f["name"] in cs), None)
            if k is not None:
                per[k]["found"] += 1
                per[k]["matched_spans"] += i is not None
            if i is None and rest_share(f, gesture_segs) > OVER:
                false_here += 1
                false_classes[f["name"]] += 1
        rest = max(0.0, rec["duration"] - covered(gesture_segs))
        rest_seconds += rest
        false_total += false_here
        per_recording[Path(rec["path"]).stem] = {"false_spans": false_here, "rest_seconds": rest}
    classes = {k: {"precision": p["matched_spans"] / p["found"] if p["found"] else None,
                   "recall": p["segments_found"] / p["segments"] if p["segments"] else None,
                   "fragments": p["matched_spans"] - p["segments_found"], **p} for k, p in per.items()}
    tf = sum(p["found"] for p in per.values())
    ts = sum(p["segments"] for p in per.values())
    return {
        "recordings": len(recordings),
        "precision": sum(p["matched_spans"] for p in per.values()) / tf if tf else None,
        "recall": sum(p["segments_found"] for p in per.values()) / ts if ts else None,
        "per_class": classes,
        "false_spans": false_total,
        "rest_minutes": rest_seconds / 60.0,
        "false_per_minute": false_total / (rest_seconds / 60.0) if rest_seconds > 0 else None,
        "false_per_recording": {k: v["false_spans"] for k, v in per_recording.items()},
        "false_classes": dict(false_classes.most_common()),
    }


# ------------------------------------------------------------------------------------------ report

def _truth(r: dict, desc: Description) -> tuple[str, ...]:
    return desc.classes.get(r["label"], (r["label"],))


def confusion(rows: list[dict], desc: Description | None = None) -> dict[str, Counter]:
    """Label -> Counter of predictions."""
    desc = desc or _LEGACY
    m: dict[str, Counter] = {t: Counter() for t in desc.classes}
    for r in rows:
        m.setdefault(r["label"], Counter())[r["predicted"]] += 1
    return m


_LEGACY = Description("labels.csv", "labels.csv", ".", "*", "csv", {}, {c: (c,) for c in LABELS}, GESTURES)


def report(rows: list[dict], wall: float, workers: int, setup: float = 0.0, desc: Description | None = None,
           recordings: list[dict] | None = None) -> dict:
    """The figures; ``wall`` seconds in all, of which ``setup`` (imports, building the recogniser) came first.

    ``desc``: what the labels mean (default: a ``labels.csv`` of class names);
    ``recordings``: add the spotting figures (:func:`spotting`).
    """
    desc = desc or _LEGACY
    m = confusion(rows, desc)
    ok = [r["predicted"] in _truth(r, desc) for r in rows]
    columns = desc.candidates + ("none",)
    targets = list(dict.fromkeys(desc.target(l) for l in desc.classes))
    per_class = {}
    for k in targets:
        cs = tuple(k.split("|"))
        tp = sum(1 for r, good in zip(rows, ok) if desc.target(r["label"]) == k and good)
        predicted = sum(1 for r in rows if r["predicted"] in cs)
        actual = sum(1 for r in rows if desc.target(r["label"]) == k)
        per_class[k] = {"precision": tp / predicted if predicted else None, "recall": tp / actual if actual else None,
                        "support": actual}
    groups_by: dict[str, list[bool]] = defaultdict(list)
    for r, good in zip(rows, ok):
        groups_by[r.get(desc.by) or "-"].append(good)
    # every class reported beside the label's own (hard negatives included): what a user of `motive classify` sees
    groups: dict[str, list[dict]] = defaultdict(list)
    for r in rows:
        groups[r.get("content") or r["label"]].append(r)
    also: dict[str, dict] = {}
    for g, members in sorted(groups.items()):
        seen = Counter(c for r in members for c in {n.split(" ")[0] for n in r["ranked"]} - set(_truth(r, desc)))
        first = Counter(r["ranked"][0].split(" ")[0] if r["ranked"] else "none" for r in members)
        also[g] = {"clips": len(members), "label": members[0]["label"],
                   "top_ranked": dict(first.most_common()),
                   "also_reported": {c: n / len(members) for c, n in seen.most_common()}}
    wrong = Counter((r["label"], r["predicted"]) for r, good in zip(rows, ok) if not good)
    gesture = [good for r, good in zip(rows, ok) if _truth(r, desc) != ("none",)]
    nothing = [good for r, good in zip(rows, ok) if _truth(r, desc) == ("none",)]
    n = max(1, len(rows))
    rep = {
        "dataset": desc.name,
        "clips": len(rows),
        "accuracy": sum(ok) / n,
        "accuracy_gestures": sum(gesture) / len(gesture) if gesture else None,
        "accuracy_none": sum(nothing) / len(nothing) if nothing else None,
        "candidates": list(desc.candidates),
        "columns": list(columns),
        "confusion": {t: dict(m[t]) for t in m},
        "titles": {t: desc.title(t) for t in m},
        "per_class": per_class,
        "accuracy_by": desc.by,
        "accuracy_by_style": {s: sum(v) / len(v) for s, v in sorted(groups_by.items())},
        "top_confusions": [{"label": desc.title(a), "predicted": b, "clips": c} for (a, b), c in wrong.most_common(8)],
        "other_classes": also,
        "misclassified": [{k: r.get(k) for k in ("file", "label", "predicted", "style", "ranked", "error")}
                          for r, good in zip(rows, ok) if not good],
        "errors": sum(r["error"] is not None for r in rows),
        "wall_seconds": wall,
        "setup_seconds": setup,
        # the clips' own work (read, retarget, forward kinematics, events, parse) on all workers
        "clips_per_second": len(rows) / (wall - setup) if wall > setup else None,
        "clips_per_second_with_setup": len(rows) / wall if wall > 0 else None,
        "workers": workers,
        "seconds_read": sum(r["seconds_read"] for r in rows),
        "seconds_classify": sum(r["seconds_classify"] for r in rows),
    }
    if recordings is not None:
        rep["spotting"] = spotting(recordings, desc)
        rep["notes"] = [f"{Path(x['path']).stem}: {n}" for x in recordings for n in x["notes"]]
        rep["recording_errors"] = [f"{Path(x['path']).name}: {x['error']}" for x in recordings if x["error"]]
    return rep


def _short(c: str) -> str:
    return (c.replace("_hands", "s").replace("_hand", "").replace("raise_", "raise ").replace("wave_", "wave ")
            .replace("_arm_swing", "").replace("|", "/"))


def _f(x: float | None, fmt: str = ".3f") -> str:
    return "-" if x is None else format(x, fmt)


def print_report(rep: dict) -> None:
    cols = rep.get("columns", list(LABELS))
    rows = list(rep["confusion"])
    titles = {t: _short(rep.get("titles", {}).get(t, t)) for t in rows}
    short = {c: _short(c) for c in cols}
    w = max(len(s) for s in short.values()) + 1
    lw = max([w] + [len(x) + 1 for x in titles.values()])
    print("confusion matrix (rows: label, columns: predicted)")
    print(" " * lw + "".join(f"{short[c]:>{w}}" for c in cols))
    for t in rows:
        print(f"{titles[t]:<{lw}}" + "".join(f"{rep['confusion'][t].get(c, 0):>{w}}" for c in cols))
    print()
    cw = max([18] + [len(c) + 2 for c in rep["per_class"]])
    print(f"{'class':<{cw}}{'precision':>10}{'recall':>8}{'clips':>7}")
    for c, v in rep["per_class"].items():
        print(f"{c:<{cw}}{_f(v['precision']):>10}{_f(v['recall']):>8}{v['support']:>7}")
    print()
    print("what classify ranks first, and the other classes it reports (share of clips), by content:")
    for g, v in rep["other_classes"].items():
        first = ", ".join(f"{c} {n}" for c, n in list(v["top_ranked"].items())[:3])
        others = ", ".join(f"{c} {f:.0%}" for c, f in list(v["also_reported"].items())[:5]) or "-"
        print(f"  {g:<22}{v['clips']:>4}  first: {first};  also: {others}")
    print()
    by = rep.get("accuracy_by", "style")
    print(f"accuracy by {by}: " + ", ".join(f"{s} {a:.3f}" for s, a in rep["accuracy_by_style"].items()))
    if rep.get("top_confusions"):
        print("top confusions: " + "; ".join(f"{x['label']} -> {x['predicted']} {x['clips']}" for x in rep["top_confusions"]))
    if rep["misclassified"]:
        print(f"misclassified ({len(rep['misclassified'])}):")
        for r in rep["misclassified"]:
            extra = f"  [{r['error']}]" if r["error"] else f"  ranked: {', '.join(r['ranked'][:4]) or '(nothing)'}"
            print(f"  {r['file']:<48} {r['label']:>17} -> {r['predicted']:<17}{extra}")
    sp = rep.get("spotting")
    if sp is not None:
        print()
        print(f"spotting over {sp['recordings']} recordings (find; a span matches a segment holding over half of it):")
        print(f"  {'class':<{cw}}{'precision':>10}{'recall':>8}{'segments':>10}{'found':>7}{'fragments':>11}")
        for c, v in sp["per_class"].items():
            print(f"  {c:<{cw}}{_f(v['precision']):>10}{_f(v['recall']):>8}{v['segments']:>10}{v['found']:>7}{v['fragments']:>11}")
        print(f"  false gesture spans over the rest: {sp['false_spans']} in {sp['rest_minutes']:.1f} min "
              f"({_f(sp['false_per_minute'], '.2f')} a minute); by class: "
              + (", ".join(f"{c} {n}" for c, n in sp["false_classes"].items()) or "-"))
        print("  per recording: " + ", ".join(f"{k} {v}" for k, v in sp["false_per_recording"].items()))
        for note in rep.get("notes", []):
            print(f"  note: {note}")
        for e in rep.get("recording_errors", []):
            print(f"  error: {e}")
    print()
    print(f"accuracy: {rep['accuracy']:.3f} ({round(rep['accuracy'] * rep['clips'])}/{rep['clips']})")
    print(f"speed: {_f(rep['clips_per_second'], '.1f')} clips/s ({rep['clips']} clips in "
          f"{rep['wall_seconds'] - rep['setup_seconds']:.2f} s on {rep['workers']} worker(s), after "
          f"{rep['setup_seconds']:.2f} s of setup: {_f(rep['clips_per_second_with_setup'], '.1f')} clips/s with it; "
          f"read+kinematics {rep['seconds_read']:.1f} s, classify {rep['seconds_classify']:.1f} s of worker time)")


#: The headline figures of a dataset, and whether higher is better.
HEADLINE = (("accuracy", True), ("accuracy_gestures", True), ("accuracy_none", True),
            ("spot_precision", True), ("spot_recall", True), ("false_per_minute", False))


def headline(rep: dict) -> dict[str, float | None]:
    """A dataset report's headline figures (:data:`HEADLINE`)."""
    sp = rep.get("spotting") or {}
    return {"clips": rep["clips"], "errors": rep["errors"], "accuracy": rep["accuracy"],
            "accuracy_gestures": rep.get("accuracy_gestures"), "accuracy_none": rep.get("accuracy_none"),
            "spot_precision": sp.get("precision"), "spot_recall": sp.get("recall"),
            "false_per_minute": sp.get("false_per_minute")}


def print_table(reps: dict[str, dict]) -> None:
    """One row per dataset with its headline figures."""
    print(f"{'dataset':<16}{'clips':>6}{'errors':>7}{'accuracy':>10}{'gestures':>10}{'none':>8}"
          f"{'spot P':>8}{'spot R':>8}{'false/min':>11}")
    for name, rep in reps.items():
        h = headline(rep)
        print(f"{name:<16}{h['clips']:>6}{h['errors']:>7}{_f(h['accuracy']):>10}{_f(h['accuracy_gestures']):>10}"
              f"{_f(h['accuracy_none']):>8}{_f(h['spot_precision']):>8}{_f(h['spot_recall']):>8}"
              f"{_f(h['false_per_minute'], '.2f'):>11}")
    print(f"candidates: {', '.join(next(iter(reps.values()))['candidates'])}" if reps else "no dataset")


def _reports_of(data: dict, source: str) -> dict[str, dict]:
    if isinstance(data, dict) and isinstance(data.get("datasets"), dict):
        return data["datasets"]
    if isinstance(data, dict) and "accuracy" in data:
        return {data.get("dataset") or "dataset": data}
    raise SystemExit(f"evaluate: {source}: not a report of evaluate.py --json (no 'datasets' or 'accuracy')")


def compare(before: dict[str, dict], now: dict[str, dict]) -> tuple[list[str], list[str]]:
    """Lines of the change of each headline figure per dataset, and the datasets that got worse."""
    lines, worse = [], []
    for name, rep in now.items():
        if name not in before:
            lines.append(f"{name}: not in the earlier run")
            continue
        a, b = headline(before[name]), headline(rep)
        parts, bad = [], []
        for key, up in HEADLINE:
            x, y = a.get(key), b.get(key)
            if x is None or y is None:
                continue
            d = y - x
            parts.append(f"{key} {x:.3f} -> {y:.3f} ({d:+.3f})")
            if (d < -1e-9) if up else (d > 1e-9):
                bad.append(key)
        if a["clips"] != b["clips"]:
            parts.append(f"clips {a['clips']} -> {b['clips']} (not the same clips: --limit?)")
        lines.append(f"{name}: " + ", ".join(parts) + (f"  WORSE: {', '.join(bad)}" if bad else ""))
        if bad:
            worse.append(name)
    for name in before:
        if name not in now:
            lines.append(f"{name}: not in this run")
    return lines, worse


# ------------------------------------------------------------------------------------------ running

def run(desc: Description, items: list[dict], workers: int, pool=None, setup: float = 0.0) -> tuple[dict, list[dict]]:  # noqa: ANN001
    """Classify (and, for recordings, spot in) the items; the report and the clip rows."""
    from motive._progress import progress_bar

    if pool is None and _CLASSIFIER is None:
        _init_worker()
    t0 = time.perf_counter()
    reader = desc.reader
    recordings = None
    if desc.labels_from == "segments":
        jobs = [(it["path"], it["listed"], reader, desc.candidates, desc.labels["frame_rate"]) for it in items]
        recordings = []
        with progress_bar(total=len(jobs), desc=desc.name, unit="recording", leave=True) as bar:
            for got in (pool.imap(spot_recording, jobs) if pool else map(spot_recording, jobs)):
                recordings.append(got)
                bar.update(1)
        rows = []
        for it, rec in zip(items, recordings):
            for r in rec["rows"]:
                rows.append({"recording": it["recording"], "subject": it["subject"], **r})
    else:
        by_path: dict[str, dict] = {}
        paths = [r["path"] for r in items]
        jobs = [(paths[k:k + BATCH], reader, desc.candidates) for k in range(0, len(paths), BATCH)]
        with progress_bar(total=len(items), desc=desc.name, unit="clip", leave=True) as bar:
            for job, got in zip(jobs, pool.imap(_clip_batch, jobs) if pool else map(_clip_batch, jobs)):
                for p, res in zip(job[0], got):
                    by_path[p] = res
                bar.update(len(got))
        rows = [{**it, **by_path[it["path"]]} for it in items]
    wall = time.perf_counter() - t0 + setup
    return report(rows, wall, workers, setup, desc, recordings), rows


def _pool(workers: int):  # noqa: ANN202
    fork = sys.platform.startswith("linux")
    ctx = get_context("fork") if fork else get_context()
    if fork:
        _init_worker()  # build the classifier (and import everything) once; the forked workers inherit it
    elif workers == 1:
        _init_worker()
    return ctx.Pool(workers, initializer=None if fork else _init_worker) if workers > 1 else None


def _write_jsonl(path: Path, rows: list[dict]) -> None:
    from motive._files import write_text_atomic

    keys = ("dataset", "file", "label", "style", "subject", "recording", "start", "end", "predicted", "ranked", "frames", "error")
    write_text_atomic(path, "".join(json.dumps({k: r.get(k) for k in keys if k in r or k in ("file", "label")}) + "\n"
                                    for r in rows))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Classify labelled captured data (one dataset, or every described one) "
                                             "and report accuracy, confusions, spotting and speed.")
    ap.add_argument("folder", type=Path, nargs="?", help="a folder with labels.csv and the clips (the six raise/wave classes)")
    ap.add_argument("--dataset", metavar="NAME|FILE.toml",
                    help=f"a dataset description: a name in {DATASETS} or a .toml file")
    ap.add_argument("--all", "--leave-one-out", dest="all", action="store_true",
                    help="every description in scripts/datasets: one row per dataset")
    ap.add_argument("--data", type=Path, default=DATA, help=f"root of the descriptions' folders (default {DATA})")
    ap.add_argument("--compare", type=Path, metavar="BEFORE.json", help="the change against an earlier --json run")
    ap.add_argument("--jsonl", type=Path, metavar="FILE", help="write each clip's ranked matches, one JSON object per line")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="processes (default: all cores)")
    ap.add_argument("--limit", type=int, help="only the first N clips (recordings) of each dataset")
    ap.add_argument("--json", action="store_true", help="print the report as JSON")
    a = ap.parse_args(argv)
    if a.workers < 1:
        raise SystemExit("evaluate: --workers must be >= 1")
    if a.limit is not None and a.limit < 1:
        raise SystemExit("evaluate: --limit must be >= 1")
    if sum(x is not None and x is not False for x in (a.folder, a.dataset, a.all or None)) != 1:
        raise SystemExit("evaluate: give one of FOLDER, --dataset NAME or --all")
    before = None
    if a.compare is not None:
        try:
            before = _reports_of(json.loads(a.compare.read_text(encoding="utf-8")), str(a.compare))
        except OSError as exc:
            raise SystemExit(f"evaluate: --compare {a.compare}: {exc.strerror or exc}") from None
        except json.JSONDecodeError as exc:
            raise SystemExit(f"evaluate: --compare {a.compare}: not JSON: {exc}") from None
    if a.folder is not None:
        descs = [folder_description(a.folder)]
        items = {descs[0].name: read_labels(a.folder)}
    else:
        descs = shipped_descriptions() if a.all else [find_description(a.dataset)]
        items = {d.name: read_items(d, a.data) for d in descs}
    for d in descs:
        items[d.name] = items[d.name][: a.limit]
    t0 = time.perf_counter()
    pool = _pool(a.workers)
    setup = time.perf_counter() - t0
    reps, all_rows = {}, []
    try:
        for d in descs:
            reps[d.name], rows = run(d, items[d.name], a.workers, pool, setup if not reps else 0.0)
            all_rows += [{**r, "dataset": d.name} for r in rows]
    finally:
        if pool is not None:
            pool.close()
            pool.join()
    if a.jsonl:
        _write_jsonl(a.jsonl, all_rows)
    lines, worse = compare(before, reps) if before is not None else ([], [])
    if a.json:
        json.dump({"datasets": reps} if a.all else next(iter(reps.values())), sys.stdout, indent=2)
        print()
    elif a.all:
        print_table(reps)
    else:
        print_report(next(iter(reps.values())))
        if a.jsonl:
            print(f"per-clip matches: {a.jsonl}")
    if before is not None:
        out = sys.stderr if a.json else sys.stdout
        print(f"against {a.compare}:", file=out)
        for x in lines:
            print(f"  {x}", file=out)
        if worse:
            print(f"worse on {count_of(len(worse), 'dataset')}: {', '.join(worse)}", file=out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
