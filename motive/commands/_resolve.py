"""Turn a command's ``NAME|FILE`` argument into something to show.

One helper, :func:`resolve_movement`, so every viewing command resolves names
the same way and new sources (capture files, other libraries) are added in one
place. Order:

1. a path ending in ``.bvh``: captured motion, through :mod:`motive.mocap`,
   read strictly unless ``--lenient`` (:func:`read_capture`, which turns the
   reader's warnings into ``motive: warning:`` lines), retarget with
   ``--skeleton`` and, with ``--partial``, an incomplete mapping;
2. a path ending in ``.toml``: the one movement that library file defines;
3. a movement of the one library the command reads
   (:class:`motive.commands._source.Source`: ``--db`` or ``$MOTIVE_DB``,
   else the default database, else until that exists the shipped library
   files, with a note), where the reference examples (``salute``,
   ``flagging_wave``, ``listing_3_2``) are always known;
4. anything else is one line: a path-like argument (an existing file, a
   slash, a suffix) says what the file is not, a name the closest movement
   names (:func:`motive.commands._source.not_a_movement`).

``--initial POSE`` (a pose name, ``rest`` or a ``.toml`` file defining one
pose, :meth:`motive.commands._source.Source.initial_pose`) replaces the
movement's own initial pose.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable

from ..body import Body, Pose
from ..cli import CommandError
from ._capture import add_capture_arguments, capture_error, capture_kind, read_capture, read_keypoint_file
from ._limits import add_max_samples, limit_error
from ._source import EXAMPLES, INITIAL_HELP, MOVEMENT_REMEDY, Source, not_a_movement, read_toml

__all__ = ["Resolved", "CapturedTrajectory", "resolve_movement", "EXAMPLES", "add_movement_arguments"]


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
        ``"example"``, ``"library"``, ``"file"`` or ``"bvh"``.
    initial : Pose or None
        The pose the movement starts from.
    bvh : BVH or None
        For captured motion, the file as read (to fit it without reading it again).
    """

    name: str
    body: Body
    movement: Any
    source: str
    initial: Pose | None = None
    _trajectory: Callable[[float], Any] | None = None
    bvh: Any = None

    def trajectory(self, rate: float = 60.0, max_samples: int | None = None, remedy: str = "", note: str = "") -> Any:
        """Sample the movement (or return the captured trajectory) at ``rate`` Hz.

        A movement that needs more than ``max_samples`` samples (default
        :data:`motive.kinematics.MAX_SAMPLES`) is refused before anything is
        allocated, with a one-line :class:`CommandError` naming the numbers and
        ``--max-samples``; ``note`` follows the request in it (``"(render samples
        at 60 Hz)"``) and ``remedy`` (``"give a lower --rate"``) comes first among
        the ways out. A capture's frames are as recorded.
        """
        if self._trajectory is not None:
            return self._trajectory(rate)
        from ..kinematics import MAX_SAMPLES, SampleLimitError, sample  # noqa: PLC0415

        try:
            return sample(self.movement, self.body, rate=rate, initial=self.initial,
                          max_samples=MAX_SAMPLES if max_samples is None else max_samples)
        except SampleLimitError as exc:
            raise limit_error(f"{self.name}: {exc.what}{' ' + note if note else ''}", exc, "samples", remedy) from None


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

    Read strictly unless ``--lenient``; ``--skeleton`` and ``--partial`` as
    :func:`motive.mocap.retarget_bvh` takes them. The base stays at the
    body's rest position (root travel is dropped): the legacy renderer's
    lights follow the scene's bounding box, and a body that walks metres
    towards the camera goes dark and leaves the frame.
    """
    from ..mocap.retarget import retarget_bvh  # noqa: PLC0415

    if capture_kind(path) == "keypoints":  # 3D keypoints: the trajectory read once, kept in ``bvh`` for the recogniser
        if not path.is_file():
            raise CommandError(f"{path}: no such file")
        kt = read_keypoint_file(path, args)
        ret = kt.retargeted
        orientations, positions = ret.positions(in_place=True)
        traj = CapturedTrajectory(ret.body, ret.times, orientations, positions)
        return Resolved(path.stem, ret.body, None, "bvh", None, lambda rate: traj, kt)
    bvh, _ = read_capture(path, getattr(args, "lenient", False))
    try:
        ret = retarget_bvh(bvh, getattr(args, "skeleton", None), partial=getattr(args, "partial", False))
    except ValueError as exc:  # mapping errors are ValueErrors with a located message
        raise capture_error(path, exc) from None
    orientations, positions = ret.positions(in_place=True)
    traj = CapturedTrajectory(ret.body, ret.times, orientations, positions)
    return Resolved(path.stem, ret.body, None, "bvh", None, lambda rate: traj, bvh)


def _closed_super(name: str, mv: Any) -> Any:
    from ..movement import SimpleMovement, SuperMovement, is_open  # noqa: PLC0415

    if isinstance(mv, SimpleMovement) or not isinstance(mv, SuperMovement):
        raise CommandError(f"{name!r} is a simple movement (one rotation, no joint): give a super movement that applies it to a joint")
    if is_open(mv):
        attrs = mv.open_attributes()
        more = f" and {len(attrs) - 3} more" if len(attrs) > 3 else ""
        raise CommandError(f"{name!r} is an open movement ({', '.join(attrs[:3])}{more} not single values): it stands for "
                           "many movements and this command needs one; give each of those attributes one value "
                           f"(motive classify {name} classifies it as it is)")
    return mv


def _from_toml(path: Path, src: Source) -> Resolved:
    """The one movement defined in a library file (its pose and body from the file or the library)."""
    doc = read_toml(path)
    movements = [e for e in doc.movements if not e.is_simple]  # simple movements are parts, not something to show
    if len(movements) != 1:
        names = ", ".join(e.name for e in movements)
        raise CommandError(f"{path}: defines {len(movements)} super movements{' (' + names + ')' if names else ''}; "
                           "give a file with one, or load it (motive db load) and name the movement")
    entry = movements[0]
    body, initial = src.parts(entry, doc)
    return Resolved(entry.name, body, _closed_super(entry.name, entry.movement), "file", initial)


def resolve_movement(name_or_path: str, args: argparse.Namespace) -> Resolved:
    """Resolve a ``NAME|FILE`` argument (see the module docstring for the order).

    Parameters
    ----------
    name_or_path : str
        A movement name, a ``.toml`` library file defining one movement, or a ``.bvh`` file.
    args : argparse.Namespace
        The command's options: ``--db`` is used when present, and
        ``--initial POSE`` replaces the movement's own initial pose
        (:meth:`motive.commands._source.Source.initial_pose`).

    Raises
    ------
    CommandError
        One line: for a name that names no movement, the closest names
        (:func:`motive.commands._source.not_a_movement`); for a path-like
        argument, what the file is not.
    """
    text = str(name_or_path)
    path = Path(text)
    initial = getattr(args, "initial", None)
    if capture_kind(path):
        if initial is not None:
            raise CommandError(f"{path}: captured motion starts from its own first frame; --initial is for defined movements")
        return _from_bvh(path, args)
    with Source(getattr(args, "db", None)) as src:  # opened only when a name is looked up
        if path.suffix.lower() == ".toml":
            resolved = _from_toml(path, src)
        else:
            if (path.suffix and path.exists()) or "/" in text or "\\" in text:  # a file, not a library or capture one
                raise not_a_movement(text, (), MOVEMENT_REMEDY)
            found = src.find("movement", text)
            if found is None:
                raise not_a_movement(text, src.names("movement"), MOVEMENT_REMEDY)
            entry, origin = found
            body, pose = src.parts(entry)
            resolved = Resolved(text, body, _closed_super(text, entry.movement), origin, pose)
        if initial is not None:
            resolved = replace(resolved, initial=src.initial_pose(initial))
    return resolved


def add_movement_arguments(p: argparse.ArgumentParser, samples: str = "samples of a defined movement", *,
                           rate: bool | str = True, after_spans: bool = False) -> None:
    """The ``NAME|FILE`` argument and the options every viewing command takes.

    ``--initial POSE``, ``--db URL``, ``--max-samples N`` and, for a ``.bvh``
    capture, ``--skeleton``, ``--lenient`` and ``--partial``
    (:func:`add_capture_arguments`).

    ``samples`` says what ``--max-samples`` counts for the command. With
    ``after_spans`` the ``NAME|FILE`` may be left out here, for a command whose
    ``--spans [CLASS...]`` took it (:func:`motive.commands._spans.settle_spans`
    gives it back).
    """
    from ._dbopts import DB_HELP  # noqa: PLC0415

    p.add_argument("movement", metavar="NAME|FILE", nargs="?" if after_spans else None,
                   help="a movement name (salute, flagging_wave, a library movement), a .toml file defining one movement, "
                        "or a .bvh capture")
    p.add_argument("--initial", metavar="POSE", default=None, help=INITIAL_HELP)
    p.add_argument("--db", metavar="URL", default=None, help=DB_HELP)
    add_max_samples(p, samples)
    add_capture_arguments(p, rate=rate)
