"""Turn a command's ``NAME|FILE`` argument into something to show.

One helper, :func:`resolve_movement`, so every viewing command resolves names
the same way and new sources (capture files, other libraries) are added in one
place. Order:

1. a path ending in ``.bvh``: captured motion, through :mod:`motive.mocap`,
   read strictly unless ``--lenient`` (:func:`read_capture`, which turns the
   reader's warnings into ``motive: warning:`` lines), retarget with
   ``--skeleton`` and, with ``--partial``, an incomplete mapping;
2. a path ending in ``.toml``: the one movement that library file defines;
3. a movement in the movement library (:class:`motive.store.Library`, the
   default database or ``--db``), when the library exists and has it;
4. without ``--db``, a movement of the shipped library files
   (:data:`motive.resources.LIBRARY_DIR`);
5. a reference movement from :mod:`motive.examples` (``salute``,
   ``flagging_wave``, ``listing_3_2``).

``--initial POSE`` (a pose name or a ``.toml`` file with one pose) replaces
the movement's own initial pose.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable

from ..body import Body, Pose, default_body
from ..cli import CommandError
from ._capture import add_capture_arguments, capture_error, capture_kind, read_capture, read_keypoint_file
from ._limits import add_max_samples, limit_error
from ._source import entry_parts, read_toml

__all__ = ["Resolved", "CapturedTrajectory", "resolve_movement", "resolve_pose", "EXAMPLES", "add_movement_arguments"]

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


class _Lookup:
    """Movements, poses and bodies by name: the library database when it exists, then the shipped files.

    The shipped files (:data:`motive.resources.LIBRARY_DIR`) are read once,
    only when the database does not have the name, so every command knows the
    shipped library's names from any folder, with or without ``motive db init``.
    """

    def __init__(self, args: argparse.Namespace, example: bool = False):
        self.db = getattr(args, "db", None)
        self.example = example  # a reference example is meant when nothing else has the name
        self._doc = None

    def _library(self, name: str, kind: str) -> Any | None:
        from ._source import open_store  # noqa: PLC0415

        try:
            lib = open_store(self.db)  # None: no library yet
        except CommandError:  # a library that cannot be read: say so unless an example is meant
            if self.example:
                return None
            raise
        if lib is None:
            return None
        with lib:
            found = lib.find(name, [kind])
        return found[0] if found else None

    def _shipped(self, name: str, kind: str) -> Any | None:
        if self.db is not None:  # a library was named: only that one
            return None
        if self._doc is None:
            from ..notation import read_paths  # noqa: PLC0415
            from ..resources import LIBRARY_DIR  # noqa: PLC0415

            self._doc = read_paths([LIBRARY_DIR])
        try:
            return self._doc.get(kind, name)
        except KeyError:
            return None

    def entry(self, name: str, kind: str) -> Any | None:
        """The entry of ``kind`` called ``name``, or ``None``."""
        found = self._library(name, kind)
        return found if found is not None else self._shipped(name, kind)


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


def _entry_parts(entry: Any, lookup: _Lookup, doc: Any = None) -> tuple[Body, Pose | None]:
    """The body and initial pose a movement entry names, from ``doc`` first, then the library."""
    return entry_parts(entry, lambda kind, name: lookup.entry(name, kind), doc)


def _from_toml(path: Path, args: argparse.Namespace) -> Resolved:
    """The one movement defined in a library file (its pose and body from the file or the library)."""
    doc = read_toml(path)
    movements = [e for e in doc.movements if not e.is_simple]  # simple movements are parts, not something to show
    if len(movements) != 1:
        names = ", ".join(e.name for e in movements)
        raise CommandError(f"{path}: defines {len(movements)} super movements{' (' + names + ')' if names else ''}; "
                           "give a file with one, or load it (motive db load) and name the movement")
    entry = movements[0]
    body, initial = _entry_parts(entry, _Lookup(args), doc)
    return Resolved(entry.name, body, _closed_super(entry.name, entry.movement), "file", initial)


def resolve_pose(spec: str, args: argparse.Namespace) -> Pose | None:
    """An initial pose from a name (the library, then the shipped files) or a ``.toml`` file defining one pose.

    ``"rest"`` is the rest pose (``None``: every joint at identity).
    """
    if spec == "rest":
        return None
    path = Path(spec)
    if path.suffix.lower() == ".toml":
        poses = read_toml(path).poses
        if len(poses) != 1:
            raise CommandError(f"{path}: defines {len(poses)} poses; --initial needs a file with one")
        return poses[0].pose
    found = _Lookup(args).entry(spec, "pose")
    if found is None:
        raise CommandError(f"--initial {spec}: no pose of that name (motive list --kind pose lists them; 'rest' is the rest pose)")
    return found.pose


def resolve_movement(name_or_path: str, args: argparse.Namespace) -> Resolved:
    """Resolve a ``NAME|FILE`` argument (see the module docstring for the order).

    Parameters
    ----------
    name_or_path : str
        A movement name, a ``.toml`` library file defining one movement, or a ``.bvh`` file.
    args : argparse.Namespace
        The command's options: ``--db`` is used when present, and
        ``--initial POSE`` replaces the movement's own initial pose.

    Raises
    ------
    CommandError
        With one line naming the known movements when nothing matches.
    """
    text = str(name_or_path)
    path = Path(text)
    initial = getattr(args, "initial", None)
    if capture_kind(path):
        if initial is not None:
            raise CommandError(f"{path}: captured motion starts from its own first frame; --initial is for defined movements")
        return _from_bvh(path, args)
    if path.suffix.lower() == ".toml":
        resolved = _from_toml(path, args)
    elif path.suffix and path.exists():
        raise CommandError(f"{path}: cannot show a {path.suffix} file; give a movement name, a .toml, a .bvh or a "
                           "3D keypoint file (.csv, .txt, .npy, .npz)")
    else:
        lookup = _Lookup(args, example=text in EXAMPLES)
        entry = lookup.entry(text, "movement")
        if entry is not None:
            body, pose = _entry_parts(entry, lookup)
            resolved = Resolved(text, body, _closed_super(text, entry.movement), "library", pose)
        elif text in EXAMPLES:
            resolved = Resolved(text, default_body(), _examples()[text](), "example")
        else:
            raise CommandError(f"no movement named {text!r}: try one of {', '.join(EXAMPLES)}, a library movement "
                               "(motive list), a .toml or a .bvh file")
    if initial is not None:
        resolved = replace(resolved, initial=resolve_pose(initial, args))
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
    p.add_argument("--initial", metavar="POSE", default=None,
                   help="start from this pose (a library pose, a .toml file with one pose, or rest) instead of the movement's own")
    p.add_argument("--db", metavar="URL", default=None, help=DB_HELP)
    add_max_samples(p, samples)
    add_capture_arguments(p, rate=rate)
