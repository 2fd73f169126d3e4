"""Turn a command's ``NAME|FILE`` argument into something to show.

One helper, :func:`resolve_movement`, so every viewing command resolves names
the same way and new sources (capture files, other libraries) are added in one
place. Order:

1. a path ending in ``.bvh``: captured motion, through :mod:`motive.mocap`
   (when it offers a function returning a body and a trajectory);
2. a movement in the movement library (:class:`motive.store.Library`, the
   default database or ``--db``), when the library exists and has it;
3. a reference movement from :mod:`motive.examples` (``salute``,
   ``flagging_wave``, ``listing_3_2``).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from ..body import Body, Pose, default_body
from ..cli import CommandError

__all__ = ["Resolved", "CapturedTrajectory", "resolve_movement", "EXAMPLES"]

#: Reference movements known by name without a library.
EXAMPLES: tuple[str, ...] = ("salute", "flagging_wave", "listing_3_2")


@dataclass(frozen=True)
class Resolved:
    """What a name or file stands for.

    Attributes
    ----------
    name : str
    body : Body
    movement : SuperMovement or None
        ``None`` for captured motion (a trajectory without a symbolic movement).
    source : str
        ``"example"``, ``"library"`` or ``"bvh"``.
    initial : Pose or None
        The pose the movement starts from.
    """

    name: str
    body: Body
    movement: Any
    source: str
    initial: Pose | None = None
    _trajectory: Callable[[float], Any] | None = None

    def trajectory(self, rate: float = 60.0) -> Any:
        """Sample the movement (or return the captured trajectory) at ``rate`` Hz."""
        if self._trajectory is not None:
            return self._trajectory(rate)
        from ..kinematics import sample  # noqa: PLC0415

        return sample(self.movement, self.body, rate=rate, initial=self.initial)


def _examples() -> dict[str, Callable[[], Any]]:
    from .. import examples  # noqa: PLC0415

    return {n: getattr(examples, n) for n in EXAMPLES}


@dataclass(frozen=True, eq=False)
class CapturedTrajectory:
    """Captured motion on a body: what the viewer needs of a trajectory, without a movement.

    Attributes
    ----------
    body : Body
    times : ndarray, shape ``(T,)``, seconds
    orientations : ndarray, shape ``(T, J, 4)``, body frame
    positions : ndarray, shape ``(T, J, 3)``, metres
    movement : None
    """

    body: Body
    times: Any
    orientations: Any
    positions: Any
    movement: Any = None


def _from_bvh(path: Path, args: argparse.Namespace) -> Resolved:
    """A .bvh file retargeted onto the default body by :mod:`motive.mocap`, played in place.

    The base stays at the body's rest position (root travel is dropped): the
    legacy renderer's lights follow the scene's bounding box, and a body that
    walks metres towards the camera goes dark and leaves the frame.
    """
    try:
        from ..mocap import read_bvh  # noqa: PLC0415
        from ..mocap.retarget import retarget_bvh  # noqa: PLC0415
    except ImportError:
        raise CommandError(
            f"{path}: BVH playback needs motive.mocap to turn a .bvh file into a body and a trajectory "
            "(motive.mocap.retarget.retarget_bvh), which this installation lacks"
        ) from None
    if not path.exists():
        raise CommandError(f"{path}: no such file")
    try:
        ret = retarget_bvh(read_bvh(path), getattr(args, "skeleton", None))
    except ValueError as exc:  # BVHError and mapping errors are ValueErrors with a located message
        raise CommandError(f"{path}: {str(exc).splitlines()[0]}") from None
    orientations, positions = ret.positions(in_place=True)
    traj = CapturedTrajectory(ret.body, ret.times, orientations, positions)
    return Resolved(path.stem, ret.body, None, "bvh", None, lambda rate: traj)


def _from_library(name: str, args: argparse.Namespace) -> Resolved | None:
    """The movement ``name`` from the library, or ``None`` when there is no library or no such movement."""
    try:
        from ..store import Library, LibraryError, SchemaError  # noqa: PLC0415
    except ImportError:
        return None
    try:
        lib = Library(getattr(args, "db", None))
    except LibraryError:  # no library yet (NotInitialisedError is one)
        return None
    except SchemaError as exc:  # a library this motive cannot read: say so unless an example is meant
        if name in EXAMPLES:
            return None
        raise CommandError(str(exc)) from None
    with lib:
        found = lib.find(name, ["movement"])
        if not found:
            return None
        entry = found[0]
        body = default_body()
        if entry.body:
            body = lib.body(entry.body).body
        initial = lib.pose(entry.pose).pose if entry.pose else None
    from ..movement import SimpleMovement, SuperMovement, is_open  # noqa: PLC0415

    mv = entry.movement
    if isinstance(mv, SimpleMovement) or not isinstance(mv, SuperMovement):
        raise CommandError(f"{name!r} is a simple movement (one rotation, no joint): show a super movement that applies it to a joint")
    if is_open(mv):
        raise CommandError(f"{name!r} is an open movement (some attribute is a range or free): close it before showing it")
    return Resolved(name, body, mv, "library", initial)


def resolve_movement(name_or_path: str, args: argparse.Namespace) -> Resolved:
    """Resolve a ``NAME|FILE`` argument (see the module docstring for the order).

    Parameters
    ----------
    name_or_path : str
        A movement name or a ``.bvh`` file.
    args : argparse.Namespace
        The command's options (``--db`` is used when present).

    Raises
    ------
    CommandError
        With one line naming the known movements when nothing matches.
    """
    text = str(name_or_path)
    path = Path(text)
    if path.suffix.lower() == ".bvh":
        return _from_bvh(path, args)
    if path.suffix and path.exists():
        raise CommandError(f"{path}: cannot show a {path.suffix} file; give a movement name or a .bvh file")
    lib = _from_library(text, args)
    if lib is not None:
        return lib
    examples = _examples()
    if text in examples:
        mv = examples[text]()
        return Resolved(text, default_body(), mv, "example")
    raise CommandError(f"no movement named {text!r}: try one of {', '.join(EXAMPLES)}, a library movement, or a .bvh file")
