"""The interactive environment: a Python prompt with motive's vocabulary and a live window.

``motive repl`` starts :func:`main`. In scope: everything in :mod:`motive`
(``quat``, ``axis``, ``interp``, ``simple``, ``super_movement``, ``sample``,
``default_body``, the operations ...), the reference movements as values
(``salute``, ``flagging_wave``, ``listing_3_2``), ``library`` (the movement
library, when one exists) and :func:`move`.

``move(movement)`` plays the movement on the body in a window beside the
prompt, as the reference's ``move`` did, and returns at once: the window
runs in a child process (open3d windows must stay on one thread, and the
prompt keeps the main one), fed through a multiprocessing queue. Each call
replaces what the window shows. Without a display ``move`` says so and
renders to a file when asked: ``move(salute, to="salute.gif")``.
"""

from __future__ import annotations

import atexit
import code
import contextlib
import multiprocessing as mp
import os
import queue as queue_mod
import sys
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["Stage", "move", "namespace", "main"]


def _payload(traj: Any, name: str, loop: bool, speed: float) -> dict[str, Any]:
    return {
        "body": traj.body.to_dict(),
        "times": np.asarray(traj.times),
        "orientations": np.asarray(traj.orientations),
        "positions": np.asarray(traj.positions),
        "name": name,
        "loop": loop,
        "speed": speed,
    }


def _clip(msg: dict[str, Any]):
    from .body import Body  # noqa: PLC0415
    from .view.scene import Clip  # noqa: PLC0415

    return Clip(Body.from_dict(msg["body"]), msg["times"], msg["orientations"], msg["positions"], msg["name"])


def _window_process(q: "mp.Queue[Any]") -> None:
    """Child process: open the window on the first clip, then show each new one."""
    from .view.window import play  # noqa: PLC0415

    first = q.get()
    if first == "quit":
        return

    def poll() -> Any:
        got = None
        while True:  # take the newest message, drop older ones
            try:
                msg = q.get_nowait()
            except queue_mod.Empty:
                return got
            except (EOFError, OSError):
                return "quit"
            if msg == "quit":
                return "quit"
            got = (_clip(msg), None, msg["loop"])

    try:
        play(_clip(first), loop=first["loop"], speed=first["speed"], title="motive", poll=poll, quiet=True)
    except KeyboardInterrupt:
        pass
    except Exception as exc:  # the prompt must survive whatever the window does
        print(f"motive: window: {exc}", file=sys.stderr)


class Stage:
    """The live window beside the prompt (a child process running :func:`motive.view.window.play`)."""

    def __init__(self) -> None:
        self._proc: Any = None
        self._queue: Any = None

    @property
    def alive(self) -> bool:
        return self._proc is not None and self._proc.is_alive()

    def show(self, trajectory: Any, name: str, loop: bool = False, speed: float = 1.0) -> None:
        """Show a trajectory, opening the window if it is not open."""
        if not self.alive:
            ctx = mp.get_context("spawn")
            self._queue = ctx.Queue()
            self._proc = ctx.Process(target=_window_process, args=(self._queue,), daemon=True, name="motive-window")
            self._proc.start()
        self._queue.put(_payload(trajectory, name, loop, speed))

    def close(self, timeout: float = 5.0) -> None:
        """Close the window and wait for its process."""
        if self._proc is None:
            return
        if self._proc.is_alive():
            try:
                self._queue.put("quit")
            except (OSError, ValueError):
                pass
            self._proc.join(timeout)
            if self._proc.is_alive():
                self._proc.terminate()
                self._proc.join(2.0)
        self._proc = None


_STAGE = Stage()
atexit.register(_STAGE.close)


def _trajectory(movement: Any, body: Any, initial: Any, joint: str | None) -> tuple[Any, str]:
    from .kinematics import sample  # noqa: PLC0415

    if hasattr(movement, "orientations") and hasattr(movement, "positions"):
        mv = getattr(movement, "movement", None)
        return movement, getattr(mv, "name", "") or "trajectory"
    traj = sample(movement, body, rate=60.0, initial=initial, joint=joint)
    return traj, getattr(movement, "name", "") or "movement"


def move(movement: Any, body: Any = None, *, to: str | os.PathLike[str] | None = None, initial: Any = None,
         joint: str | None = None, loop: bool = False, speed: float = 1.0, size: tuple[int, int] | None = None,
         fps: float = 12.0) -> Path | None:
    """Animate a movement on the body: in the live window, or into a file.

    Parameters
    ----------
    movement : SuperMovement, SimpleMovement (with ``joint=``) or Trajectory
    body : Body, optional
        Default :func:`motive.default_body`.
    to : path, optional
        Render to ``.png`` (the last pose), ``.gif`` or ``.mp4`` instead of the
        window; works without a display.
    initial : Pose, optional
        The pose the movement starts from.
    joint : str, optional
        The joint a simple movement moves.
    loop : bool
        Keep playing it in the window (default: once, then hold the last pose;
        press R in the window to replay).
    speed : float
        Movement seconds per second.
    size : (int, int), optional
        Image size for ``to`` (default 240x320 GIF, 480x640 PNG, 640x480 MP4).
    fps : float
        Frame rate for ``to`` animations.

    Returns
    -------
    The written path with ``to``, else ``None``.
    """
    from .view.window import display_problem  # noqa: PLC0415

    traj, name = _trajectory(movement, body, initial, joint)
    if to is not None:
        from .view.offscreen import Renderer, frame_times, save  # noqa: PLC0415
        from .view.scene import Clip, Scene  # noqa: PLC0415

        clip = Clip.from_trajectory(traj, name)
        ext = Path(to).suffix.lower()
        w, h = size or {".gif": (240, 320), ".png": (480, 640)}.get(ext, (640, 480))
        times = [clip.end] if ext == ".png" else np.minimum(clip.start + frame_times(0.0, clip.duration / speed, fps) * speed, clip.end)
        with Renderer(Scene([clip]), w, h) as r:
            path = save(r.frames(times), to, fps)
        print(f"move: wrote {path}")
        return path
    problem = display_problem()
    if problem:
        print(f"move: {problem}; render to a file instead: move({name or 'movement'}, to='{name or 'movement'}.gif')")
        return None
    _STAGE.show(traj, name, loop=loop, speed=speed)
    return None


def open_prompt_library(db: str | None = None) -> Any:
    """The library the prompt's ``library`` is, by the rule every command follows (:data:`motive.cli.LIBRARY_RULE`).

    ``db`` (``--db``), else ``$MOTIVE_DB``, else the default database; until
    the default exists, the shipped library files loaded into an in-memory
    library, with the one note reading commands give (what is added to it
    from the prompt is not kept). A library that is named but missing or
    unreadable is a :class:`motive.cli.CommandError`. The caller closes it.
    """
    import argparse  # noqa: PLC0415

    from .commands._dbopts import keep_library  # noqa: PLC0415

    return keep_library(argparse.Namespace(db=db), write=True, shipped=True)


def namespace(db: str | None = None, library: Any = None) -> dict[str, Any]:
    """The prompt's global names; ``library`` as given, else as :func:`open_prompt_library` opens it (the caller
    closes it)."""
    import motive  # noqa: PLC0415
    from . import examples  # noqa: PLC0415

    ns: dict[str, Any] = {"__name__": "__console__", "__doc__": None, "motive": motive, "np": np}
    for n in motive.VOCABULARY:
        ns[n] = getattr(motive, n)
    ns["salute"] = examples.salute()
    ns["flagging_wave"] = examples.flagging_wave()
    ns["listing_3_2"] = examples.listing_3_2()
    ns["examples"] = examples
    ns["move"] = move
    ns["library"] = library if library is not None else open_prompt_library(db)
    try:
        from .recognition import classify  # noqa: PLC0415

        ns["classify"] = classify
    except Exception:
        pass
    return ns


BANNER = """motive {version} interactive environment
In scope: quat, axis, interp, simple, super_movement, sample, default_body, salute, flagging_wave,
listing_3_2, library (library["salute"], "wave_right_hand" in library, for e in library){classify},
and move(movement) to see it (move(m, to="out.gif") renders to a file).
{display}Ctrl-D or exit() to leave."""


def main(argv: list[str] | None = None, db: str | None = None) -> int:
    """Run the prompt until end of input on the library ``db`` names (:func:`open_prompt_library`); close the
    window and the library on the way out."""
    import motive  # noqa: PLC0415
    from .view.window import display_problem  # noqa: PLC0415

    with contextlib.ExitStack() as stack:
        lib = open_prompt_library(db)
        stack.callback(lib.close)  # closed whatever happens next
        ns = namespace(library=lib)
        from .cli import print_notes  # noqa: PLC0415

        print_notes()  # which library the prompt reads, before the prompt
        problem = display_problem()
        display = f"No window here ({problem}).\n" if problem else "move() opens a window beside this prompt.\n"
        banner = BANNER.format(version=motive.__version__, classify=", classify" if "classify" in ns else "",
                               display=display)
        console = code.InteractiveConsole(ns)
        try:
            console.interact(banner=banner, exitmsg="")
        except SystemExit:
            pass
        finally:
            _STAGE.close()
    return 0
