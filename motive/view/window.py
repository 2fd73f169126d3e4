"""Play clips in a real-time window (open3d's legacy ``VisualizerWithKeyCallback``).

The window runs on its own clock: a clip advances with wall time (times
``speed``), whatever the frame rate, and loops (with a short hold on the
last pose) unless told not to. Keys:

=====================  ======================================
space                  pause / resume
right arrow or ``.``   pause and step forward one frame (1/30 s)
left arrow or ``,``    pause and step back one frame
``R``                  restart (and reset the camera)
``+`` / ``=``, ``-``   faster / slower (x1.25 per press)
``Q`` or Esc           quit
=====================  ======================================

The mouse turns, pans and zooms the view as open3d's viewer does. The loop
stops cleanly on Q/Esc, on the window's close button, on SIGTERM, on Ctrl-C
and after an optional time limit; the window is destroyed in ``finally``.

Everything runs on the calling thread: open3d renders black from any other
thread. Without a display :func:`play` raises :class:`NoDisplay` at once
(open3d 0.20 would otherwise render into an invisible buffer forever).
"""

from __future__ import annotations

import os
import re
import signal
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

from ._o3d import have_display, open3d
from .offscreen import apply_camera, configure, default_camera
from .scene import Clip, Scene

__all__ = ["NoDisplay", "PlayResult", "Clock", "play", "view_side_by_side", "display_problem", "KEYS_HELP"]

KEYS_HELP = "keys: space pause, right/left or . , step, R restart, +/- speed, Q/Esc quit"

STEP = 1.0 / 30.0
HOLD = 0.6  # seconds the last pose is held before a loop starts again


class NoDisplay(RuntimeError):
    """There is no display to open a window on; the message suggests ``motive render``."""


def display_problem() -> str | None:
    """Why a window cannot be opened here, or ``None`` when it can.

    Checks ``DISPLAY``/``WAYLAND_DISPLAY`` and, for a local X display
    (``:N``), that its socket exists.
    """
    if not have_display():
        return "no display (DISPLAY and WAYLAND_DISPLAY are not set)"
    disp = os.environ.get("DISPLAY", "")
    m = re.match(r"^(?:unix)?:(\d+)(?:\.\d+)?$", disp)
    if m and not os.environ.get("WAYLAND_DISPLAY"):
        sock = Path(f"/tmp/.X11-unix/X{m.group(1)}")
        if not sock.exists():
            return f"no X server answers on DISPLAY={disp} ({sock} does not exist)"
    return None


@dataclass(frozen=True)
class PlayResult:
    """How a :func:`play` session ended.

    Attributes
    ----------
    reason : str
        ``"quit"`` (Q/Esc), ``"closed"`` (window closed), ``"time limit"``,
        ``"sigterm"``, ``"interrupt"`` (Ctrl-C) or ``"finished"`` (no loop,
        and ``exit_at_end``).
    frames : int
        Frames drawn.
    seconds : float
        Wall time in the loop.
    """

    reason: str
    frames: int
    seconds: float

    @property
    def fps(self) -> float:
        """Frames per second drawn."""
        return self.frames / self.seconds if self.seconds > 0 else 0.0


class Clock:
    """Movement time driven by wall time: pause, step, restart and speed.

    Parameters
    ----------
    start, end : float
        The clip's time span, seconds.
    speed : float
        Movement seconds per wall second.
    loop : bool
        Start again after ``end`` (plus a short hold); else stop at ``end``.
    now : callable
        Wall clock (seconds); ``time.perf_counter`` by default.
    """

    def __init__(self, start: float, end: float, speed: float = 1.0, loop: bool = True,
                 now: Callable[[], float] = time.perf_counter):
        if not speed > 0:
            raise ValueError(f"speed must be > 0, got {speed}")
        self.start, self.end, self.loop = float(start), float(end), bool(loop)
        self.speed = float(speed)
        self._now = now
        self._base = self.start  # movement time at the wall time _wall
        self._wall = now()
        self.paused = False

    def time(self) -> float:
        """Movement time now, seconds, in ``[start, end]``."""
        if self.paused:
            t = self._base
        else:
            t = self._base + (self._now() - self._wall) * self.speed
        span = self.end - self.start
        if t > self.end:
            if self.loop and span > 0:
                period = span + HOLD * self.speed
                k = (t - self.start) // period
                if k >= 1:
                    self._base -= k * period  # keep the numbers small
                    t -= k * period
                t = min(t, self.end)
            else:
                t = self.end
        return max(t, self.start)

    @property
    def finished(self) -> bool:
        """True once a non-looping clock has reached its end."""
        return not self.loop and self.time() >= self.end

    def _rebase(self) -> None:
        t = self.time()
        self._base, self._wall = t, self._now()

    def toggle(self) -> None:
        """Pause or resume."""
        self._rebase()
        self.paused = not self.paused

    def step(self, frames: int) -> None:
        """Pause and move by ``frames`` steps of 1/30 s (negative goes back)."""
        self._rebase()
        self.paused = True
        self._base = min(max(self._base + frames * STEP, self.start), self.end)

    def restart(self) -> None:
        """Back to the start (keeps paused/playing)."""
        self._base, self._wall = self.start, self._now()

    def scale_speed(self, factor: float) -> None:
        """Multiply the speed (kept in [1/16, 16])."""
        self._rebase()
        self.speed = min(max(self.speed * factor, 1.0 / 16.0), 16.0)


def _as_clips(trajectories: Any) -> list[Clip]:
    if isinstance(trajectories, (Clip,)) or hasattr(trajectories, "orientations"):
        trajectories = [trajectories]
    return [Clip.from_trajectory(t) for t in trajectories]


def play(
    clips: Any,
    labels: Sequence[str] | None = None,
    *,
    speed: float = 1.0,
    loop: bool = True,
    time_limit: float | None = None,
    size: tuple[int, int] = (800, 600),
    title: str = "motive",
    max_fps: float | None = 60.0,
    exit_at_end: bool = False,
    poll: Callable[[], Any] | None = None,
    quiet: bool = False,
    captions: Sequence[tuple[float, float, str]] = (),
) -> PlayResult:
    """Open a window and play one or more clips (side by side) in real time.

    Parameters
    ----------
    clips : Clip, Trajectory, a sequence of them, or a Scene
        Shown left to right in the image; they share one clock. A
        :class:`~motive.view.scene.Scene` built beforehand (see
        :func:`motive.commands.view.view_scene`) is shown as it is, and
        ``labels`` and ``captions`` are then its own.
    labels : sequence of str, optional
        One per clip, written on the floor.
    speed : float
        Movement seconds per wall second.
    loop : bool
        Start again after the end; otherwise hold the last pose.
    time_limit : float, optional
        Close after this many wall seconds.
    size : (int, int)
        Window width and height, pixels.
    title : str
        Window title.
    max_fps : float or None
        Cap on the frame rate (``None``: as fast as it goes, for benchmarks).
    exit_at_end : bool
        With ``loop=False``, close when the clip ends.
    poll : callable, optional
        Called once per frame; may return a new clip, sequence of clips or
        ``(clips, labels)`` or ``(clips, labels, loop)`` to show instead (the
        camera is reframed and the clock restarts), or the string ``"quit"``.
    quiet : bool
        Do not print the key help.
    captions : sequence of (start, end, text)
        Text on the floor while the clock is within a span (see
        :class:`~motive.view.scene.Scene`), e.g. the classes found in a recording.

    Returns
    -------
    PlayResult

    Raises
    ------
    NoDisplay
        When there is no display (see :func:`display_problem`).
    """
    problem = display_problem()
    if problem:
        raise NoDisplay(f"{problem}: use 'motive render' to render to an image file instead")
    o3d = open3d()
    scene = clips if isinstance(clips, Scene) else Scene(_as_clips(clips), labels=labels, captions=captions)
    vis = o3d.visualization.VisualizerWithKeyCallback()
    state = {"stop": None}
    clock = Clock(scene.start, scene.end, speed=speed, loop=loop)
    main_thread = threading.current_thread() is threading.main_thread()
    old_term = None

    def stop(reason: str) -> None:
        if state["stop"] is None:
            state["stop"] = reason

    if main_thread:
        old_term = signal.signal(signal.SIGTERM, lambda *_: stop("sigterm"))
    t_begin = time.perf_counter()
    frames = 0
    try:
        if not vis.create_window(window_name=title, width=int(size[0]), height=int(size[1]), visible=True):
            raise NoDisplay("open3d could not open a window: use 'motive render' to render to an image file instead")
        configure(vis)

        def show(new: Scene) -> None:
            nonlocal scene, clock
            vis.clear_geometries()
            scene = new
            default_camera(scene, int(size[0]), int(size[1]))  # labels sized for the window before their meshes are made
            for g in scene.geometries():
                vis.add_geometry(g)
            reset_camera()
            clock = Clock(scene.start, scene.end, speed=clock.speed, loop=loop)

        def reset_camera() -> None:
            p = vis.get_view_control().convert_to_pinhole_camera_parameters()
            w, h = p.intrinsic.width, p.intrinsic.height
            apply_camera(vis, default_camera(scene, w or int(size[0]), h or int(size[1])))

        default_camera(scene, int(size[0]), int(size[1]))  # labels sized for the window before their meshes are made
        for g in scene.geometries():
            vis.add_geometry(g)
        reset_camera()

        def key(fn: Callable[[], None]) -> Callable[[Any], bool]:
            def cb(_vis: Any) -> bool:
                fn()
                return False
            return cb

        def restart() -> None:
            clock.restart()
            reset_camera()

        bindings: dict[int, Callable[[], None]] = {
            32: lambda: clock.toggle(),
            262: lambda: clock.step(1), ord("."): lambda: clock.step(1),
            263: lambda: clock.step(-1), ord(","): lambda: clock.step(-1),
            ord("R"): restart,
            ord("="): lambda: clock.scale_speed(1.25), 334: lambda: clock.scale_speed(1.25),
            ord("-"): lambda: clock.scale_speed(0.8), 333: lambda: clock.scale_speed(0.8),
            ord("Q"): lambda: stop("quit"), 256: lambda: stop("quit"),
        }
        for code, fn in bindings.items():
            vis.register_key_callback(code, key(fn))
        if not quiet:
            print(f"motive: playing {', '.join(c.name or 'movement' for c in scene.clips)} ({KEYS_HELP})", file=sys.stderr)
        frame_time = 1.0 / max_fps if max_fps else 0.0
        t_begin = time.perf_counter()
        while state["stop"] is None:
            t_frame = time.perf_counter()
            if time_limit is not None and t_frame - t_begin >= time_limit:
                stop("time limit")
                break
            if poll is not None:
                got = poll()
                if isinstance(got, str) and got == "quit":
                    stop("quit")
                    break
                if got is not None:
                    new_clips, new_labels, new_loop = (tuple(got) + (None, None))[:3] if isinstance(got, tuple) else (got, None, None)
                    if new_loop is not None:
                        loop = bool(new_loop)
                    show(Scene(_as_clips(new_clips), labels=new_labels))
            scene.set_time(clock.time())
            for g in scene.moving_geometries():
                vis.update_geometry(g)
            if not vis.poll_events():
                stop("closed")
                break
            vis.update_renderer()
            frames += 1
            if exit_at_end and clock.finished:
                stop("finished")
                break
            if frame_time:
                rest = frame_time - (time.perf_counter() - t_frame)
                if rest > 0:
                    time.sleep(rest)
    except KeyboardInterrupt:
        stop("interrupt")
    finally:
        seconds = time.perf_counter() - t_begin
        try:
            vis.destroy_window()
        finally:
            del vis
            if main_thread and old_term is not None:
                signal.signal(signal.SIGTERM, old_term)
    return PlayResult(state["stop"] or "closed", frames, seconds)


def view_side_by_side(
    trajectories: Sequence[Any],
    labels: Sequence[str],
    *,
    to: str | os.PathLike[str] | None = None,
    size: tuple[int, int] | None = None,
    fps: float = 12.0,
    **play_options: Any,
) -> PlayResult | Path:
    """Show several movements side by side, labelled, playing in step.

    This is the view ``motive view --matches`` uses: the movement first, then
    an exemplar of each class it matched.

    Parameters
    ----------
    trajectories : sequence of Trajectory or Clip
        Shown from the image's left to its right, on one clock.
    labels : sequence of str
        One per trajectory, written on the floor in front of it.
    to : path, optional
        Render to this file (``.png`` still of the last pose, ``.gif``,
        ``.mp4``) instead of opening a window; needs no display.
    size : (int, int), optional
        Width and height in pixels; default 480 px per body by 540 for a
        file, 1280x720 for the window.
    fps : float
        Frame rate of a rendered animation.
    **play_options
        Passed to :func:`play` (``speed``, ``loop``, ``time_limit`` ...).

    Returns
    -------
    PlayResult when a window was shown, the written path when ``to`` was given.
    """
    clips = _as_clips(list(trajectories))
    labels = list(labels)
    if len(labels) != len(clips):
        raise ValueError(f"view_side_by_side: {len(clips)} trajectories but {len(labels)} labels")
    if to is not None:
        from .offscreen import Renderer, frame_times, save  # noqa: PLC0415

        w, h = size or (min(1600, 360 * len(clips)), 540)
        scene = Scene(clips, labels=labels)
        ext = Path(to).suffix.lower()
        times = [scene.end] if ext == ".png" else frame_times(scene.start, scene.end, fps)
        with Renderer(scene, w, h) as r:
            return save(r.frames(times), to, fps)
    return play(clips, labels, size=size or (1280, 720), **play_options)
