"""A capture on the command line (a ``.bvh``, or a 3D keypoint file: ``.csv``, ``.txt``, ``.npy``, ``.npz``):
one way to tell its kind (:func:`capture_kind`), read it, map it and report its problems.

Every command that reads a capture (``import``, ``export-bvh``, the viewing
commands through :mod:`._resolve`, ``classify`` and ``find``) takes
:func:`add_capture_arguments` and reads with :func:`read_capture`; the
recognising commands take the capture as a trajectory, without fitting, from
:func:`read_trajectory`.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..cli import CommandError, warn

__all__ = ["add_capture_arguments", "capture_error", "capture_kind", "rate_of", "read_capture", "read_keypoint_file",
           "read_trajectory"]


def capture_kind(path: Path | str) -> str | None:
    """``"bvh"``, ``"keypoints"`` or ``None`` (not a capture): the one place a command tells a capture by suffix and
    content (:func:`motive.mocap.keypoints.keypoint_kind`)."""
    if not Path(path).suffix:  # a name such as ``salute``: no capture format is without a suffix, and
        return None            # motive.mocap (62 ms of the start-up) need not be imported to say so
    from ..mocap.keypoints import keypoint_kind  # noqa: PLC0415

    return keypoint_kind(path)


def rate_of(args: argparse.Namespace | None) -> float | None:
    """``--rate HZ`` as a number (``None`` when not given); a value that is not a positive number is one line."""
    text = getattr(args, "rate_hz", None)
    if text is None:
        return None
    try:
        rate = float(text)
    except ValueError:
        raise CommandError(f"--rate: not a number: {str(text)[:80]!r}") from None
    if not (rate > 0) or rate == float("inf"):
        raise CommandError(f"--rate must be a positive number of frames per second, got {str(text)[:80]}")
    return rate


def read_keypoint_file(path: Path | str, args: argparse.Namespace | None = None) -> Any:
    """A 3D keypoint file as a :class:`~motive.mocap.keypoints.KeypointTrajectory` on the default body.

    ``--skeleton``, ``--rate`` and ``--partial`` from ``args``. Frames dropped
    where the skeleton was lost are one ``motive: warning:`` line; every bad
    file is one :class:`CommandError` line naming the file and row.
    """
    import warnings  # noqa: PLC0415

    from ..mocap.keypoints import KeypointError, KeypointWarning, read_keypoints  # noqa: PLC0415

    rate = rate_of(args)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", KeypointWarning)
        try:
            traj = read_keypoints(path, getattr(args, "skeleton", None), rate,
                                  partial=getattr(args, "partial", False))
        except KeypointError as exc:
            raise capture_error(path, exc) from None
    for w in caught:
        if issubclass(w.category, KeypointWarning):
            warn(" ".join(str(w.message).split()))
        else:  # not ours: pass it on unchanged
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return traj


def not_a_file(path: Path | str) -> CommandError:
    """The one line for a capture ``path`` that is not a file: a folder (with the command that reads a
    folder of captures, ``motive batch import``) or nothing at all."""
    if Path(path).is_dir():
        return CommandError(f"{path}: is a folder, not a capture file; to import every .bvh file in it, run "
                            f"`motive batch import {path} --store` (or --jsonl OUT)")
    return CommandError(f"{path}: no such file")


def capture_error(path: Path | str, exc: Exception) -> CommandError:
    """A reading or retargeting error as one line, ``path: message``, in the command line's words.

    The path is not repeated when the message starts with it; the library's
    ``strict=False`` and ``partial=True`` become ``--lenient`` and ``--partial``.
    """
    msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    msg = msg.replace("strict=False", "--lenient").replace("partial=True, --partial", "--partial")
    return CommandError(msg if msg.startswith(str(path)) else f"{path}: {msg}")


def read_capture(path: Path, lenient: bool = False) -> tuple[Any, list[str]]:
    """Read a BVH file for a command: ``(bvh, notes)``; each note is printed as one ``motive: warning:`` line.

    Strict unless ``lenient``: a frame count that disagrees with the data is a
    one-line :class:`CommandError` naming file and line, with ``--lenient`` as
    the way out. A lenient read's :class:`~motive.mocap.BVHWarning` s are
    printed with :func:`motive.cli.warn` and returned (for JSON output), never
    shown by Python's warnings machinery; other warnings pass on unchanged.
    """
    import warnings  # noqa: PLC0415

    from ..mocap import BVHError, BVHWarning, read_bvh  # noqa: PLC0415

    if not Path(path).is_file():
        raise not_a_file(path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", BVHWarning)
        try:
            bvh = read_bvh(path, strict=not lenient)
        except BVHError as exc:
            raise capture_error(path, exc) from exc
    notes = []
    for w in caught:
        if issubclass(w.category, BVHWarning):
            notes.append(" ".join(str(w.message).split()))
        else:  # not ours: pass it on unchanged
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    for n in notes:
        warn(n)
    return bvh, notes


def add_capture_arguments(p: argparse.ArgumentParser, prefix: str = "for a .bvh capture: ", *,
                          rate: bool | str = True) -> None:
    """``--skeleton``, ``--rate``, ``--lenient`` and ``--partial``: how a command reads and maps a capture.

    ``rate``: ``False`` leaves ``--rate`` out (a command with its own); a
    string is its help (a command whose ``--rate`` also means something else).
    ``--rate`` is kept as text in ``args.rate_hz``; :func:`rate_of` reads it.
    """
    p.add_argument("--skeleton", metavar="PRESET|MAPPING", default=None,
                   help=f"{prefix}bandai, cmu, mixamo (.bvh), kinect-v1, kinect-v2, mediapipe-pose, coco-17, h36m-17 "
                        "(3D keypoint files: .csv, .txt, .npy, .npz), or a .toml/.json file mapping motive joints to "
                        "capture joints (default: detect)")
    if rate:
        p.add_argument("--rate", dest="rate_hz", metavar="HZ", default=None,
                       help=rate if isinstance(rate, str) else
                       "for a 3D keypoint file: its frames are HZ per second, ignoring the file's times "
                       "(default: the file's times, resampled at their median rate)")
    p.add_argument("--lenient", action="store_true",
                   help=f"{prefix}read a file whose frame count disagrees with its data: take the complete frames it "
                        "holds, with a one-line warning (default: refuse it)")
    p.add_argument("--partial", action="store_true",
                   help=f"{prefix}accept a skeleton mapping that leaves joints of the body's limbs out (they are "
                        "carried rigidly; default: refuse it, naming them)")


def read_trajectory(path: Path | str, args: argparse.Namespace | None = None, bvh: Any = None, *,
                    recognise: bool = False) -> Any:
    """A ``.bvh`` (or 3D keypoint) file as a :class:`~motive.kinematics.Trajectory` on the default body, not fitted.

    What the recogniser reads (fitting simple movements is for import and
    storage). ``args`` supplies ``--skeleton``, ``--lenient`` and ``--partial``
    (:func:`add_capture_arguments`); without it the file is read strictly with
    a detected skeleton. ``bvh``: the file already read (it is not read
    again). Errors are one-line :class:`CommandError` s. ``recognise``: the trajectory is for the
    recogniser, so a recording longer than it takes
    (:data:`~motive.recognition.recogniser.MAX_RECOGNISER_SAMPLES`) is refused, naming the file, as soon
    as its frame count is known (before retargeting).
    """
    from ..mocap import trajectory_from_bvh  # noqa: PLC0415
    from ..mocap.keypoints import KeypointTrajectory  # noqa: PLC0415
    from ..recognition.recogniser import check_recording_length  # noqa: PLC0415

    if isinstance(bvh, KeypointTrajectory) or (bvh is None and capture_kind(path) == "keypoints"):
        traj = bvh if bvh is not None else read_keypoint_file(path, args)
        if recognise:
            n = len(traj.times)
            check_recording_length(n, float(traj.times[-1] - traj.times[0]) if n else 0.0, str(path))
        return traj
    if bvh is None:
        bvh, _ = read_capture(Path(path), getattr(args, "lenient", False))
    if recognise:
        check_recording_length(bvh.n_frames, max(bvh.n_frames - 1, 0) * bvh.frame_time, str(path))
    try:
        return trajectory_from_bvh(bvh, getattr(args, "skeleton", None), partial=getattr(args, "partial", False))
    except ValueError as exc:  # mapping errors are ValueErrors with a located message
        raise capture_error(path, exc) from None
