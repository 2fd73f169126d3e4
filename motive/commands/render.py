"""``motive render``: draw a movement to a PNG still, a strip of frames, a GIF or an MP4, without a display."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any, Sequence

from .._text import count_of
from ..cli import CommandError, emit
from ._limits import bounded_int, check_count
from ._resolve import add_movement_arguments, resolve_movement
from ._spans import add_spans_argument, captions_of, settle_spans, spans_for

#: The rate (Hz) a defined movement is sampled at to be drawn; frames between samples are interpolated.
RATE = 60.0

#: Most frames of a ``--frames N`` strip: 100. A strip is one image, N frames
#: side by side: 100 frames 480 pixels wide are 48,000 pixels and about 90 MB
#: of pixels, past which an image viewer cannot show it (an animation is the
#: GIF's or MP4's).
MAX_STRIP_FRAMES = 100


def parse_size(text: str) -> tuple[int, int]:
    """``"640x480"`` -> ``(640, 480)``; raises ``argparse.ArgumentTypeError`` otherwise."""
    try:
        w, h = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must be WIDTHxHEIGHT in pixels, e.g. 640x480, got {text!r}") from None
    if not (16 <= w <= 8192 and 16 <= h <= 8192):
        raise argparse.ArgumentTypeError(f"size {w}x{h}: each side must be 16..8192 pixels")
    return w, h


def parse_times(text: str) -> list[float]:
    """``"7"`` or ``"0,2.5,5"`` -> seconds."""
    try:
        out = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--at takes seconds, or several separated by commas, got {text!r}") from None
    if not out:
        raise argparse.ArgumentTypeError("--at needs at least one time")
    return out


def default_still_time(resolved: Any, clips: Sequence[Any], peak: float | None = None) -> float:
    """The time (seconds) of a still when ``--at`` is not given.

    * with ``--matches``, ``peak``: when the movement is turned furthest from
      its first pose (each exemplar is shown at its own);
    * a capture (``.bvh``, keypoints: no symbolic movement), its moment of
      most movement (:meth:`~motive.view.scene.Clip.most_moved_time`): its
      last frame is usually the rest pose it ends in;
    * a defined movement, its end: the pose it moves to (``salute`` ends
      with the hand across the chest).
    """
    if peak is not None:
        return float(peak)
    if resolved.movement is None:
        return clips[0].most_moved_time()
    return max(c.end for c in clips)


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "render",
        parents=[common],
        help="render a movement to .png, .gif or .mp4 (no display needed)",
        description=(
            "Render a movement on the body offscreen (CPU). A .png is a still at --at SECONDS, framed on the pose "
            "it shows (default: a defined movement's end, the pose it moves to; a capture's moment of most movement, "
            "as its last frame is usually the rest pose; with --matches, when the movement is furthest from its "
            "first pose), "
            "or a strip of frames when --at lists several times or --frames N is given; .gif and .mp4 are "
            "animations at --fps frames per second. --spans writes the class of each occurrence that motive find "
            "finds in the movement on the floor while it lasts."
        ),
    )
    add_movement_arguments(p, f"samples (a defined movement is sampled at {RATE:g} Hz) or frames", after_spans=True)
    p.add_argument("-o", "--output", required=True, metavar="FILE", help="output file: .png, .gif or .mp4")
    p.add_argument("--size", type=parse_size, default=None, metavar="WxH", help="image size in pixels (default 480x640 stills, 240x320 GIF, 640x480 MP4)")
    p.add_argument("--fps", type=float, default=None, metavar="N", help="animation frame rate (default 12 for GIF, 30 for MP4)")
    p.add_argument("--at", type=parse_times, default=None, metavar="SECONDS", help="time of the still, or times of a strip (comma separated); default: a defined movement's "
                        "end, a capture's frame farthest from its first and last poses (joints' summed distance, "
                        "root travel and turning taken away), with --matches the movement's peak")
    p.add_argument("--frames", type=bounded_int(1, MAX_STRIP_FRAMES), default=None, metavar="N",
                   help=f"a .png strip of N frames spread over the movement (1 to {MAX_STRIP_FRAMES})")
    p.add_argument("--speed", type=float, default=1.0, help="animation speed, movement seconds per second (default 1)")
    p.add_argument("--matches", action="store_true",
                   help="render the movement beside an exemplar of each class it matches (labelled, in step)")
    p.add_argument("--trace", action="append", default=[], metavar="JOINT",
                   help="draw the whole path of JOINT as a line (repeat for several), e.g. --trace right_wrist")
    add_spans_argument(p, "write on the floor, in every frame,")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    settle_spans(args)
    out = Path(args.output)
    ext = out.suffix.lower()
    if ext not in (".png", ".gif", ".mp4"):
        raise CommandError(f"{out}: the output must end in .png, .gif or .mp4")
    if out.parent and not out.parent.exists():
        raise CommandError(f"{out}: directory {out.parent} does not exist")
    if args.fps is not None and not args.fps > 0:
        raise CommandError(f"--fps must be > 0, got {args.fps}")
    if not args.speed > 0:
        raise CommandError(f"--speed must be > 0, got {args.speed}")
    if args.frames is not None and (args.frames < 1 or ext != ".png"):
        raise CommandError("--frames N needs N >= 1 and a .png output (a strip)")
    if args.at is not None and ext != ".png":
        raise CommandError("--at picks stills: use it with a .png output")
    if args.spans is not None and args.matches:
        raise CommandError("--spans and --matches: give one (--matches shows exemplars beside the movement, "
                           "--spans the classes found in it over time)")
    resolved = resolve_movement(args.movement, args)
    import numpy as np  # noqa: PLC0415

    from ..view import ViewUnavailable  # noqa: PLC0415
    from ..view.offscreen import Renderer, default_camera, frame_count, frame_times, image_size, save  # noqa: PLC0415
    from ..view.scene import Clip, Scene  # noqa: PLC0415

    still_at = None
    if args.matches:
        from ._matches import matches_for, peak_time  # noqa: PLC0415

        trajs, labels = matches_for(resolved, args.movement, args)
        still_at = peak_time(trajs[0])
    else:
        trajs = [resolved.trajectory(RATE, args.max_samples, note=f"(render samples movements at {RATE:g} Hz)")]
        labels = None
    clips = [Clip.from_trajectory(t, name) for t, name in zip(trajs, labels or [resolved.name])]
    spans = spans_for(resolved, args.movement, args) if args.spans is not None else None
    if still_at is not None and ext == ".png" and args.at is None and not args.frames:
        # one still of several movements: each exemplar at its own peak, moved in time onto the input's
        from dataclasses import replace  # noqa: PLC0415

        clips = [clips[0]] + [replace(c, times=c.times + (still_at - peak_time(t))) for c, t in zip(clips[1:], trajs[1:])]
    default_size = {".png": (480, 640), ".gif": (240, 320), ".mp4": (640, 480)}[ext]
    if len(clips) > 1:
        default_size = (default_size[0] * len(clips) * 3 // 4, default_size[1] * 3 // 4 + 60)
    w, h = args.size or default_size
    start, end = min(c.start for c in clips), max(c.end for c in clips)
    outside = [t for t in (args.at or []) if not start - 1e-9 <= t <= end + 1e-9]
    if outside:
        raise CommandError(f"--at {', '.join(f'{t:g}' for t in outside)}: outside {resolved.name}, which runs from "
                           f"{start:g} to {end:g} s")
    fps = args.fps or (12.0 if ext == ".gif" else 30.0)
    if args.frames:
        check_count(args.frames, args, f"--frames {args.frames}", "frames")
    elif ext != ".png":
        wall = (end - start) / args.speed
        check_count(frame_count(0.0, wall, fps), args, f"--fps {fps:g} for {wall:g} s ({resolved.name} at --speed {args.speed:g})",
                    "frames", "give a lower --fps, a higher --speed")
    if ext == ".png":
        if args.frames:
            times = np.linspace(start, end, args.frames)
        else:
            if args.at is not None:
                times = np.asarray(args.at, dtype=float)
            else:
                times = np.asarray([default_still_time(resolved, clips, still_at)])
    else:
        # wall-clock frames: at speed s, frame k shows movement time start + k * s / fps
        times = start + frame_times(0.0, (end - start) / args.speed, fps) * args.speed
        times = np.minimum(times, end)
    try:
        try:
            scene = Scene(clips, labels, traces=args.trace, captions=captions_of(spans or []))
        except ValueError as exc:
            raise CommandError(str(exc)) from None
        camera = None
        if len(times) == 1 and len(clips) == 1:  # a still: centred on the pose it shows
            camera = default_camera(scene, w, h, at=float(times[0]))
        with Renderer(scene, w, h, camera) as r:
            shown: list[str] = []
            images = r.frames(times, each=lambda _t: shown.append(scene.caption))
    except ViewUnavailable as exc:
        raise CommandError(str(exc)) from None
    path = save(images, out, fps)
    kind = "still" if len(images) == 1 else ("strip" if ext == ".png" else "animation")
    fw, fh = image_size(path)  # the file's own pixels: a strip is its frames side by side
    text = f"{path}: {resolved.name} {kind}, {count_of(len(images), 'frame')}, {fw}x{fh}"
    if (fw, fh) != (w, h):
        text += f" (each frame {w}x{h})"
    if ext != ".png":
        text += f", {fps:g} fps"
    data = {"path": str(path), "movement": resolved.name, "frames": len(images), "width": fw, "height": fh,
            "frame_width": w, "frame_height": h,
            "fps": fps if ext != ".png" else None, "times": [float(t) for t in times]}
    if spans is not None:
        data["spans"] = [s.to_dict() for s in spans]
        if ext == ".png":
            data["captions"] = shown  # the class(es) written in each frame ("" between spans)
        text += f", {count_of(len(spans), 'span')} of classes shown" + "".join(f"\n  {s}" for s in spans)
    emit(args, data, text)
    return 0
