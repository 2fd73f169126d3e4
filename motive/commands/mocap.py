"""``motive import`` (BVH captures into movements) and ``motive export-bvh`` (movements to BVH)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from .._text import count_of
from ..cli import CommandError, emit
from ._capture import add_capture_arguments, capture_error, capture_kind, not_a_file, rate_of, read_capture
from ._dbopts import db_options, open_library
from ._limits import add_max_samples, bounded_int


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "import", parents=[common, db_options()], help="retarget BVH captures onto the body and fit them with simple movements",
        description="Read BVH files, carry them onto the default body (rest-pose alignment, facing +z, metres) and "
                    "fit every joint's track with simple movements within --tolerance degrees RMS. Prints the "
                    "error per joint; --store adds each fitted movement and its initial pose to the library.")
    p.add_argument("files", nargs="+", metavar="FILE",
                   help="a .bvh capture or a 3D keypoint file (.csv, .txt, .npy, .npz)")
    add_capture_arguments(p, "")
    p.add_argument("--tolerance", type=float, default=5.0, metavar="DEG", help="RMS error per joint to fit within (default 5)")
    p.add_argument("--max-steps", type=bounded_int(1), default=None, metavar="N", help="at most N simple movements per joint")
    p.add_argument("--min-duration", type=float, default=0.0, metavar="S", help="shortest simple movement, seconds")
    p.add_argument("--keep-facing", action="store_true", help="do not turn the capture to face +z")
    p.add_argument("--name", default=None, help="movement name (with several files: a prefix); default the file's stem")
    p.add_argument("--store", action="store_true", help="add the movements and their initial poses to the library, "
                   "which must exist (motive db load --shipped or motive db init creates it)")
    p.add_argument("--summary", action="store_true", help="one line per file instead of the per-joint table")
    p.set_defaults(func=run_import)

    e = sub.add_parser(
        "export-bvh", parents=[common, db_options()], help="write a movement sampled on its body as a BVH file",
        description="Sample a movement (library name, reference example, or a .bvh capture) on its body and write "
                    "it as BVH (ZXY rotation channels, OFFSETs from the body).")
    e.add_argument("name", metavar="NAME")
    e.add_argument("-o", "--output", required=True, metavar="FILE", help="the .bvh file to write")
    e.add_argument("--rate", type=float, default=30.0, metavar="HZ", help="frames per second (default 30)")
    e.add_argument("--scale", type=float, default=1.0, help="file units per metre (100 for centimetres; default 1)")
    add_capture_arguments(e, "for a .bvh NAME: ", rate=False)
    add_max_samples(e, "frames of a defined movement")
    e.set_defaults(func=run_export)


def _names(files: list[Path], name: str | None) -> list[str]:
    if name is None:
        return [f.stem for f in files]
    if len(files) == 1:
        return [name]
    return [f"{name}_{f.stem}" for f in files]


def _import_keypoints(f: Path, args: argparse.Namespace, notes: dict) -> Any:
    """A 3D keypoint file read, retargeted and fitted for ``motive import``; its warnings noted under ``f``."""
    import warnings  # noqa: PLC0415

    from ..cli import warn  # noqa: PLC0415
    from ..mocap import KeypointError, KeypointWarning, capture_from_keypoints  # noqa: PLC0415

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", KeypointWarning)
        try:
            c = capture_from_keypoints(f, args.skeleton, tolerance_deg=args.tolerance, rate=rate_of(args), name=f.stem,
                                       face_forward=not args.keep_facing, max_steps=args.max_steps,
                                       min_duration=args.min_duration, partial=args.partial)
        except KeypointError as exc:
            raise capture_error(f, exc) from None
    notes[f] = [" ".join(str(w.message).split()) for w in caught if issubclass(w.category, KeypointWarning)]
    for line in notes[f]:
        warn(line)
    return c


def run_import(args: argparse.Namespace) -> int:
    from .._progress import progress_bar

    from ..mocap import BVHError, capture_from_bvh

    if not args.tolerance > 0:
        raise CommandError(f"--tolerance must be > 0, got {args.tolerance}")
    files = [Path(f) for f in args.files]
    for f in files:
        if not f.is_file():
            raise not_a_file(f)
    if args.store:  # before any fitting: --store adds to a library, it never creates one (db init, db load do)
        try:
            with open_library(args):
                pass
        except CommandError as exc:
            raise CommandError(f"import --store: {exc}") from None
    names = _names(files, args.name)
    captures = []
    bar = progress_bar(list(zip(files, names)), desc="import", unit="file", leave=True,
                       progress=None if len(files) >= 2 else False)
    notes: dict[Path, list[str]] = {}
    for f, n in bar:
        if capture_kind(f) == "keypoints":  # 3D keypoints: --skeleton and --rate; a dropped-frames note is a warning
            c = _import_keypoints(f, args, notes)
            captures.append((f, n, c))
            continue
        bvh, notes[f] = read_capture(f, args.lenient)
        try:
            c = capture_from_bvh(bvh, args.skeleton, tolerance_deg=args.tolerance, name=f.stem,
                                 face_forward=not args.keep_facing, max_steps=args.max_steps,
                                 min_duration=args.min_duration, partial=args.partial)
        except (BVHError, ValueError, KeyError) as exc:
            raise capture_error(f, exc) from exc
        captures.append((f, n, c))
    stored: list[str] = []
    if args.store:
        stored = _store(args, captures)
    data = []
    lines = []
    for f, n, c in captures:
        d = c.to_dict()
        d["file"] = str(f)
        d["name"] = n
        d["warnings"] = notes[f]
        data.append(d)
        r = c.report
        um = c.retargeted.unmapped
        head = (f"{f}: {n}, skeleton {c.retargeted.skeleton}, {r.frames} frames ({d['duration']:.2f} s), "
                f"{r.step_count} simple movements, worst RMS {r.worst_rms_deg:.2f} deg "
                f"(tolerance {r.tolerance_deg:g}: {'met' if r.ok else 'NOT met'})"
                + (f"; partial mapping: {len(um)} joints not mapped, carried rigidly ({', '.join(um)})" if um else ""))
        lines.append(head if args.summary else head + "\n" + str(r) + "\n")
    if stored:
        n = len(stored) // 2
        lines.append(f"stored {count_of(n, 'movement')} and {'its initial pose' if n == 1 else 'their initial poses'}: "
                     f"{', '.join(stored[1::2])}")
    emit(args, {"captures": data, "stored": stored}, "\n".join(lines).rstrip())
    return 0


def _store(args: argparse.Namespace, captures: list) -> list[str]:
    from ..notation import MovementEntry, PoseEntry

    entries = []
    names: list[str] = []
    for f, n, c in captures:
        pose_name = f"{n}.start"
        r = c.report
        try:
            entries.append(PoseEntry(pose_name, c.initial, f"first frame of {f.name}"))
            entries.append(MovementEntry(
                n, c.movement,
                f"fitted from {f.name} (skeleton {c.retargeted.skeleton}; worst RMS {r.worst_rms_deg:.2f} deg, "
                f"tolerance {r.tolerance_deg:g})", pose=pose_name))
        except ValueError as exc:
            raise CommandError(f"{f}: cannot store as {n!r}: {exc}") from exc
        names += [pose_name, n]
    with open_library(args, write=True) as lib:  # an existing library (checked before fitting)
        lib.add_all(entries)
    return names


def run_export(args: argparse.Namespace) -> int:
    from ..kinematics import SampleLimitError
    from ..mocap import movement_to_bvh, retarget_bvh, trajectory_to_bvh, write_bvh
    from ._limits import limit_error
    from ._resolve import resolve_movement

    from ..mocap.bvh_types import MAX_FRAME_TIME, MIN_FRAME_TIME

    if not args.rate > 0:
        raise CommandError(f"--rate must be > 0, got {args.rate}")
    # the frame times a BVH may have (checked by movement_to_bvh after the frame count, which names --max-samples)
    rate_ok = 1.0 / MAX_FRAME_TIME <= args.rate <= 1.0 / MIN_FRAME_TIME
    if not args.scale > 0:
        raise CommandError(f"--scale must be > 0, got {args.scale}")
    if Path(args.output).suffix.lower() != ".bvh":  # before any work: nothing is written under another file type
        raise CommandError(f"-o {args.output}: export-bvh writes BVH; give an output file ending in .bvh "
                           f"(e.g. -o {Path(args.output).with_suffix('.bvh').name if Path(args.output).name else 'out.bvh'})")
    if Path(args.name).suffix.lower() == ".bvh":  # a capture: retargeted onto the body, frames as captured
        src = Path(args.name)
        cap, _ = read_capture(src, args.lenient)
        try:
            r = retarget_bvh(cap, args.skeleton, partial=args.partial)
        except ValueError as exc:
            raise capture_error(src, exc) from exc
        bvh = trajectory_to_bvh(r.body, r.local, cap.frame_time, r.root_positions, scale=args.scale)  # as captured
        label = f"{src.stem} (capture, skeleton {r.skeleton})"
    elif capture_kind(args.name) == "keypoints":  # 3D keypoints: retargeted, at the file's own times
        from ._capture import read_keypoint_file  # noqa: PLC0415

        src = Path(args.name)
        if not src.is_file():
            raise not_a_file(src)
        r = read_keypoint_file(src, args).retargeted
        bvh = trajectory_to_bvh(r.body, r.local, r.frame_time or 1.0 / args.rate, r.root_positions, scale=args.scale)
        label = f"{src.stem} (3D keypoints, skeleton {r.skeleton})"
    else:
        res = resolve_movement(args.name, args)
        try:
            bvh = movement_to_bvh(res.movement, res.body, res.initial, rate=args.rate, scale=args.scale,
                                  max_samples=args.max_samples)
        except SampleLimitError as exc:
            raise limit_error(f"{res.name}: {exc.what}", exc, "frames", "give a lower --rate") from None
        except ValueError:
            if rate_ok:
                raise
            raise CommandError(f"--rate must be from {1.0 / MAX_FRAME_TIME:g} to {1.0 / MIN_FRAME_TIME:g} Hz "
                               f"(a BVH's frame time is from {MIN_FRAME_TIME:g} to {MAX_FRAME_TIME:g} s), "
                               f"got {args.rate:g}") from None
        label = f"{res.name} ({res.source})"
    out = Path(args.output)
    if out.parent and not out.parent.exists():
        raise CommandError(f"{out.parent}: no such folder")
    write_bvh(bvh, out, precision=9)
    emit(args, {"name": args.name, "file": str(out), "frames": bvh.n_frames, "frame_time": bvh.frame_time,
                "joints": bvh.n_joints},
         f"wrote {out}: {label}, {bvh.n_frames} frames at {1.0 / bvh.frame_time:g} Hz, {bvh.n_joints} joints")
    return 0
