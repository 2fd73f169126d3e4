"""``motive view``: play a movement on the body in a real-time window."""

from __future__ import annotations

import argparse
from typing import Any

from .._text import count_of
from ..cli import CommandError, emit
from .._progress import progress_bar
from ._resolve import Resolved, add_movement_arguments, resolve_movement
from ._spans import add_spans_argument, captions_of, settle_spans, spans_for
from .render import parse_size


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "view",
        parents=[common],
        help="play a movement in a window (needs a display; see 'motive render' without one)",
        description=(
            "Open a window and play the movement on the body in real time, looping. Keys: space pause, "
            "right/left arrow or . , step, R restart, +/- speed, Q or Esc quit. The mouse turns the view. "
            "--spans shows the class of each occurrence that motive find finds in the movement while it lasts."
        ),
    )
    add_movement_arguments(p, "samples (a defined movement is sampled at 60 Hz)", after_spans=True)
    p.add_argument("--speed", type=float, default=1.0, help="movement seconds per second (default 1)")
    p.add_argument("--once", action="store_true", help="play once and close at the end instead of looping")
    p.add_argument("--time-limit", type=float, default=None, metavar="SECONDS", help="close after this many seconds")
    p.add_argument("--size", type=parse_size, default=(800, 600), metavar="WxH", help="window size (default 800x600)")
    p.add_argument("--matches", action="store_true", help="show the movement beside an exemplar of each class it matches")
    add_spans_argument(p, "show on the floor")
    p.set_defaults(func=run)


def view_scene(resolved: Resolved, args: argparse.Namespace, progress: bool | None = None) -> tuple[Any, list | None]:
    """What the window will show, built before it opens: the scene and the spans found (``None`` without ``--spans``).

    The seconds before the window shows go here: finding the spans,
    classifying the movement for ``--matches``, sampling it, building the
    bodies' meshes (and importing open3d). A bar of these steps, named as
    each starts, shows on stderr (``progress=None``: only when stderr is a
    terminal).
    """
    from ..view.scene import Clip, Scene  # noqa: PLC0415

    steps = (["finding spans"] if args.spans is not None else []) + \
        ["classifying for --matches" if args.matches else "sampling", "building meshes"]
    bar = progress_bar(total=len(steps), desc="view", unit="step", progress=progress)
    done: list[str] = []

    def step() -> None:  # the step before is done; name the next
        if done:
            bar.update(1)
        done.append(steps[len(done)])
        bar.set_description_str(f"view: {done[-1]}", refresh=False)
        bar.refresh()  # a few slow steps: each one shown as it starts, whatever tqdm's least interval

    try:
        spans = None
        if args.spans is not None:
            step()
            spans = spans_for(resolved, args.movement, args)
        step()
        if args.matches:
            from ._matches import matches_for  # noqa: PLC0415

            trajs, labels = matches_for(resolved, args.movement, args)
            clips = [Clip.from_trajectory(t, name) for t, name in zip(trajs, labels)]
        else:
            traj = resolved.trajectory(60.0, args.max_samples, note="(view samples movements at 60 Hz)")
            clips, labels = [Clip.from_trajectory(traj, resolved.name)], None  # a capture has no movement to name it
        step()
        scene = Scene(clips, labels, captions=captions_of(spans or []))
        from ..view.offscreen import default_camera  # noqa: PLC0415

        default_camera(scene, *args.size)  # labels sized for the window (fit_labels) before their meshes are made
        scene.geometries()  # the meshes (and open3d) now, not while the window waits
        bar.update(1)
        bar.refresh()
    finally:
        bar.close()
    return scene, spans


def run(args: argparse.Namespace) -> int:
    settle_spans(args)
    from ..view import ViewUnavailable  # noqa: PLC0415
    from ..view.window import NoDisplay, display_problem, play  # noqa: PLC0415

    if not args.speed > 0:
        raise CommandError(f"--speed must be > 0, got {args.speed}")
    if args.time_limit is not None and not args.time_limit > 0:
        raise CommandError(f"--time-limit must be > 0, got {args.time_limit}")
    if args.spans is not None and args.matches:
        raise CommandError("--spans and --matches: give one (--matches shows exemplars beside the movement, "
                           "--spans the classes found in it over time)")
    resolved = resolve_movement(args.movement, args)
    problem = display_problem()
    if problem:
        more = " --spans" if args.spans is not None else ""
        raise CommandError(f"{problem}: render to a file instead, e.g. "
                           f"motive render {args.movement}{more} -o {resolved.name}.gif")
    try:
        scene, spans = view_scene(resolved, args)  # a bar of its steps on a terminal
        result = play(scene, speed=args.speed, loop=not args.once, exit_at_end=args.once, time_limit=args.time_limit,
                      size=args.size, title=f"motive: {resolved.name}" + (" and its classes" if args.matches else ""))
    except NoDisplay as exc:
        raise CommandError(f"{exc}, e.g. motive render {args.movement} -o {resolved.name}.gif") from None
    except ViewUnavailable as exc:
        raise CommandError(str(exc)) from None
    data = {"movement": resolved.name, "reason": result.reason, "frames": result.frames,
            "seconds": round(result.seconds, 3), "fps": round(result.fps, 1)}
    text = f"{resolved.name}: {result.frames} frames in {result.seconds:.1f} s ({result.fps:.0f} fps), {result.reason}"
    if spans is not None:
        data["spans"] = [s.to_dict() for s in spans]
        text += f"; {count_of(len(spans), 'span')} of classes shown" + "".join(f"\n  {s}" for s in spans)
    emit(args, data, text)
    return {"interrupt": 130, "sigterm": 143}.get(result.reason, 0)
