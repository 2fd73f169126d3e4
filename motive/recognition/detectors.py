"""The event layer: named detectors turn a trajectory into timed events.

A *detector* is defined once, by name, in ``grammars/detectors.toml`` and
referenced by that name from the event grammar (the classes' ``rules``):
its events are the grammar's terminals. Two kinds:

``state``
    A per-sample condition (an orientation criterion of :mod:`.criteria`,
    plain data under ``when``), e.g. "the right wrist is above the right
    shoulder". Each run of samples inside it gives up to three events:
    ``NAME+`` (entered, when the run begins after the first sample; it starts
    where the joints involved began to move towards the state), ``NAME``
    (held, when the run lasts at least ``min_seconds`` or reaches the end:
    the last pose is held after a movement ends; with ``still``, a run that
    ends before the last sample only when the joints come to rest in it,
    slower than that, body heights per second, for half of ``min_seconds``:
    a pose held, not one the limb passes through) and ``NAME-`` (left, when
    the run ends before the last sample; it ends where the joints came to
    rest).
``travel`` / ``step`` / ``stride``
    The hips travelling along an axis (body heights per second, smoothed over
    half a second), or a joint of a lifted leg (its foot ``lift`` body heights
    above the other) moving along an axis relative to the hips: stepping, also
    on the spot (``step``: at least ``min_speed`` at each moment; ``stride``:
    over each whole lift, from lift-off to set-down, the joint ends at least
    ``min_travel`` body heights further along the axis than it began, the
    direction of the step whatever its speed profile).
    They emit events as state detectors do.
``swing``
    Oscillation of a segment, as the signed angle (degrees) of its direction
    towards ``along`` (``asin(u . along)``), while a state detector
    (``during``) holds. Turning points are found with a hysteresis that is
    the larger of an absolute floor (``floor``: degrees, or body heights for ``measure = "length"``; above sensor jitter) and
    ``relative`` times the largest swing in the same stretch: a movement's
    swings are measured against its own range, so quiet waves count. Every
    swing between two turning points is an event ``NAME`` (the movement into
    the stretch and out of it are not swings); swings between
    half the hysteresis and the hysteresis are emitted as *candidates* with
    confidence ``amplitude / hysteresis`` (0.5-1), so that a swing too small
    to be sure of costs probability in the parse instead of vanishing.
    With ``minus = [from, to]`` the signal is the segment's angle *minus*
    that second segment's (one limb against the other): it swings when the
    two swing in opposition (the arms of walking and running) and stays
    still when they swing together (clapping, a two-handed wave).
    ``relative_to = [from, to]`` takes the same difference without asking
    for opposition: one segment's swing against the segment it sits on (the
    head tipping on the trunk, whatever the trunk does).
    With ``rival = NAME`` (another angle swing detector of the same segment,
    in another plane) a swing made where the rival's gate holds too counts
    only when it is at least as large as the rival's signal moves between
    the same turning points, each measured against its own floor: the larger
    movement decides (a wave's sideways swing against a beckon's curl). With
    ``rival_everywhere = true`` the contest is held outside the rival's gate
    too, against a rival movement at least the rival's floor: a hand that
    tilts sideways while it turns up or down by more, as the arm rising into
    a raise or lowering from it carries it, is not swinging.
    With ``quadrature = NAME`` (another angle swing detector of the same
    segment, in a perpendicular plane) a swing counts only when the other
    swing turns in the middle half of it: the two components a quarter of a
    turn apart, as when the limb goes round a loop (an arm circle), not back
    and forth along a line, where both turn together (a pendulum swing of
    the arm, a slash).
    With ``rhythm = N``, N or more consecutive swings that keep one pace and
    one size (durations and amplitudes within a factor
    :data:`RHYTHM_SPREAD` of each other) count in full even where each is
    only a candidate: a deliberate movement repeated steadily (a tired wave
    of 5 degrees) is surer than any one swing of it, while a held limb's
    tremor does not keep a pace and a size.

Sided detectors (``sided = true``) are written once with ``{side}`` (and
``{other}``, ``{out}`` = the axis pointing away from the body on that side:
``-x`` right, ``x`` left, and ``{in}``, the other one, towards the midline and so
the other side's ``{out}``) and expand to ``right_NAME`` and ``left_NAME``.
A condition may include another state detector with ``{ref = "NAME"}``.

Every formula runs on arrays over all samples (numpy, no per-sample Python
loop): a captured clip, a sampled symbolic movement and a long recording go
through the same code. Units: distances in body heights, angles in degrees
for swings (radians in criteria), times in seconds.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np
from numpy.typing import NDArray

from .criteria import AllOf, AnyOf, Criterion, JointAngle, Not, OrientationNear, Relation, SegmentDirection, _vec, \
    StatePlan, criterion_from_dict, run_bounds
from .features import Features, ahead
from .peaks import find_peaks
from .._sides import expand
from .._text import plural
from ..resources import GRAMMAR_DIR

__all__ = ["Detector", "DetectorSet", "Event", "load_detectors", "detect", "detect_many", "per_sample", "DETECTORS_FILE"]

Array = NDArray[np.float64]

#: The shipped detector definitions.
DETECTORS_FILE = GRAMMAR_DIR / "detectors.toml"


@dataclass(frozen=True)
class Event:
    """One detected event.

    Attributes
    ----------
    token : str
        The grammar terminal (``NAME``, ``NAME+`` or ``NAME-``).
    start, end : float
        Seconds.
    confidence : float
        In ``(0, 1]``; the parse multiplies its probability by it.
    detector : str
        The detector's name.
    amount : float
        What was measured: a swing's amplitude (degrees), a state's duration (s).
    """

    token: str
    start: float
    end: float
    confidence: float = 1.0
    detector: str = ""
    amount: float = 0.0

    @property
    def order(self) -> tuple[float, int, str]:
        """Sort key of the event stream: the moment the event is detected (an entry at its end, where the
        state is entered; a hold or an exit at its start; a swing at its start), entries before holds
        before exits."""
        if self.token.endswith("+"):
            return (self.end, 0, self.token)
        if self.token.endswith("-"):
            return (self.start, 2, self.token)
        return (self.start, 1, self.token)

    def __str__(self) -> str:
        c = "" if self.confidence >= 0.999 else f" p={self.confidence:.2f}"
        a = f" {self.amount:.0f} deg" if self.token == self.detector and self.amount and self.detector.endswith("swing") else ""
        return f"{self.start:6.2f}-{self.end:6.2f} s  {self.token}{a}{c}"

    def to_dict(self) -> dict[str, Any]:
        return {"event": self.token, "start": round(self.start, 3), "end": round(self.end, 3),
                "confidence": round(self.confidence, 3), "amount": round(self.amount, 3)}


@dataclass(frozen=True)
class Detector:
    """A named detector (see the module docstring).

    Attributes
    ----------
    name : str
    kind : str
        ``"state"`` or ``"swing"``.
    description : str
    when : Criterion or None
        The state's condition (state detectors).
    min_seconds : float
        Shortest run that counts as held (state detectors).
    segment : tuple of str
        ``(from_joint, to_joint)`` whose direction swings (swing detectors).
    along : tuple of float
        Unit body-frame axis the swing angle is measured towards.
    during : str or None
        The state detector that gates the swings.
    floor, relative : float
        The swing hysteresis: ``max(floor, relative * largest swing)``
        (for travel detectors, ``floor`` is the least speed, body heights per second).
    measure, ends, reference
        Swing detectors: ``"angle"`` or ``"length"``; whether the stretch's
        ends count as turning points; the axis angles are measured from.
    rival : str or None
        Swing detectors: another angle swing detector of the same segment; a swing counts only
        when it is at least as large as the rival's signal moves over the same time, each measured against
        its own detector's floor (where the rival's gate holds throughout the swing).
    rival_everywhere : bool
        Swing detectors with a rival: the contest is also held where the rival's gate does not hold, when
        the rival's signal moves by at least its floor over the swing (the segment carried through the
        other plane by the limb as a whole, not a gesture in it).
    quadrature : str or None
        Swing detectors: another angle swing detector of the same segment; a swing counts only
        when that one turns in the middle half of it (a loop, not a line).
    still : float
        State detectors: when > 0, a run that ends before the last sample counts as held only when its
        joints come to rest in it, slower than this (body heights per second) for half of ``min_seconds``
        (a pose held, not passed through; a run to the end is the pose the movement ends in).
    minus, opposed
        Swing detectors: a second segment whose angle is subtracted (``minus`` and ``relative_to`` in the
        file), and whether each swing must then be made by both in opposition (``minus``) or not (``relative_to``).
    rhythm : int
        Swing detectors: when at least this many consecutive swings (0: never) keep one pace and one size
        (:data:`RHYTHM_SPREAD`), their candidates count in full (see :func:`_rhythmic`).
    joints : tuple of str
        The joints whose motion times the onset of a state.
    """

    name: str
    kind: str
    description: str = ""
    when: Criterion | None = None
    min_seconds: float = 0.0
    segment: tuple[str, str] = ("", "")
    along: tuple[float, float, float] = (1.0, 0.0, 0.0)
    during: str | None = None
    floor: float = 5.0
    relative: float = 0.35
    joints: tuple[str, ...] = ()
    measure: str = "angle"
    ends: bool = False
    reference: tuple[float, float, float] | None = None
    minus: tuple[str, str] | None = None
    #: With ``minus``: whether each swing must be made by both segments in opposition (``minus``), or the
    #: difference alone counts (``relative_to``).
    opposed: bool = True
    rival: str | None = None
    rival_everywhere: bool = False
    quadrature: str | None = None
    rhythm: int = 0
    still: float = 0.0

    @property
    def tokens(self) -> tuple[str, ...]:
        """The terminals this detector can emit."""
        return (self.name + "+", self.name, self.name + "-") if self.kind != "swing" else (self.name,)


def _inline(v: Any, raw: Mapping[str, Mapping], where: str, depth: int = 0) -> Any:
    """Replace ``{ref = NAME}`` tables by the named state detector's condition."""
    if depth > 20:
        raise ValueError(f"{where}: detector references nest too deep (a cycle?)")
    if isinstance(v, list):
        return [_inline(x, raw, where, depth) for x in v]
    if isinstance(v, Mapping):
        if set(v) == {"ref"}:
            name = v["ref"]
            d = raw.get(name)
            if d is None or d.get("kind", "state") != "state":
                raise ValueError(f"{where}: ref {name!r} names no state detector")
            return _inline(d["when"], raw, f"{where} -> {name}", depth + 1)
        return {k: _inline(x, raw, where, depth) for k, x in v.items()}
    return v


def _criterion_joints(c: Any) -> set[str]:
    """The joints of the pose ``c`` describes, which must come to rest when it is ``still`` and whose speed times
    its onsets. A ``not`` clause describes what is absent (the other arm not also out), so its joints are not
    part of the pose: a hand held out to guide is held while the other arm moves."""
    if isinstance(c, Not):
        return set()
    out: set[str] = set()
    for k in ("joint", "a", "b"):
        x = getattr(c, k, None)
        if isinstance(x, str):
            out.add(x)
    of = getattr(c, "of", None)
    for x in (of if isinstance(of, tuple) else (of,) if of is not None else ()):
        out |= _criterion_joints(x)
    return out


class DetectorSet:
    """The detectors by name (see :func:`load_detectors`).

    Attributes
    ----------
    detectors : dict
        ``name -> Detector`` in file order (a gate before the swings it gates).

    Which class wins over which, and which explains which, is the classes'
    own (``suppresses`` and ``explains`` in each class's table).
    """

    def __init__(self, detectors: Mapping[str, Detector], source: str = ""):
        self.detectors = dict(detectors)
        self.source = source
        #: What :func:`detect_many` works out once per set of detectors asked for.
        self.plans: dict[Any, Any] = {}
        for d in self.detectors.values():
            if d.kind == "swing" and d.during is not None and d.during not in self.detectors:
                raise ValueError(f"{source}: detector {d.name}: during {d.during!r} names no detector")
            for key in ("rival", "quadrature"):
                other = getattr(d, key)
                if other is None:
                    continue
                r = self.detectors.get(other)
                if r is None or r.kind != "swing" or r.measure != "angle" or r.minus is not None or r is d:
                    raise ValueError(f"{source}: detector {d.name}: {key} {other!r} names no other angle swing detector")

    def __getitem__(self, name: str) -> Detector:
        return self.detectors[name]

    def __iter__(self):
        return iter(self.detectors.values())

    def __len__(self) -> int:
        return len(self.detectors)

    @property
    def terminals(self) -> set[str]:
        return {t for d in self for t in d.tokens}

    def __repr__(self) -> str:
        return f"DetectorSet({len(self)} detectors from {self.source or 'data'})"


def _detector(name: str, d: Mapping[str, Any], raw: Mapping[str, Mapping], where: str) -> Detector:
    kind = d.get("kind", "state")
    known = {"kind", "description", "sided", "when", "min_seconds", "segment", "along", "during", "floor",
             "relative", "measure", "joint", "min_speed", "ends", "reference", "other", "lift", "hip", "foot",
             "min_travel", "minus", "relative_to", "rival", "rival_everywhere", "quadrature", "rhythm", "still"}
    extra = sorted(set(d) - known)
    if extra:
        raise ValueError(f"{where}: unknown {plural('key', len(extra))} {', '.join(extra)}; a detector takes {', '.join(sorted(known))}")
    only = {"still": "state", "quadrature": "swing", "rhythm": "swing", "relative_to": "swing", "minus": "swing",
            "rival": "swing", "rival_everywhere": "swing"}
    wrong = sorted(k for k, kd in only.items() if k in d and kind != kd)
    if wrong:
        raise ValueError(f"{where}: {', '.join(wrong)} {'is' if len(wrong) == 1 else 'are'} for "
                         f"{' and '.join(sorted({only[k] for k in wrong}))} detectors, not {kind}")
    desc = str(d.get("description", ""))
    if kind == "state":
        if "when" not in d:
            raise ValueError(f"{where}: a state detector needs 'when' (a criterion table)")
        try:
            crit = criterion_from_dict(_inline(d["when"], raw, where))
        except ValueError as exc:
            raise ValueError(f"{where}: when: {exc}") from None
        ms = float(d.get("min_seconds", 0.0))
        if not (math.isfinite(ms) and ms >= 0):
            raise ValueError(f"{where}: min_seconds must be >= 0, got {d.get('min_seconds')!r}")
        still = d.get("still", 0.0)
        if isinstance(still, bool) or not isinstance(still, (int, float)) or not (math.isfinite(still) and still >= 0):
            raise ValueError(f"{where}: still must be a speed >= 0 (body heights per second), got {still!r}")
        joints = tuple(sorted(_criterion_joints(crit)))
        if still > 0 and not joints:
            raise ValueError(f"{where}: still needs a pose whose joints come to rest; its condition names none "
                             "outside a not clause")
        return Detector(name, "state", desc, crit, ms, joints=joints, still=float(still))
    if kind == "swing":
        seg = d.get("segment")
        if not (isinstance(seg, list) and len(seg) == 2 and all(isinstance(s, str) for s in seg)):
            raise ValueError(f"{where}: segment must be [from_joint, to_joint], got {seg!r}")
        floor = float(d.get("floor", 5.0))
        rel = float(d.get("relative", 0.35))
        if not (floor > 0 and 0 <= rel < 1):
            raise ValueError(f"{where}: floor must be > 0 and relative in [0, 1)")
        rhythm = d.get("rhythm", 0)
        if not (isinstance(rhythm, int) and not isinstance(rhythm, bool) and (rhythm == 0 or rhythm >= 3)):
            raise ValueError(f"{where}: rhythm must be 0 (none) or a count of swings >= 3, got {rhythm!r}")
        rival, quad = d.get("rival"), d.get("quadrature")
        for key, other in (("rival", rival), ("quadrature", quad)):
            if other is not None and (not isinstance(other, str) or d.get("measure", "angle") != "angle"):
                raise ValueError(f"{where}: {key} must name another angle swing detector, got {other!r}")
        everywhere = d.get("rival_everywhere", False)
        if not isinstance(everywhere, bool) or (everywhere and rival is None):
            raise ValueError(f"{where}: rival_everywhere must be true or false, with a rival, got {everywhere!r}")
        measure = d.get("measure", "angle")
        if measure not in ("angle", "length"):
            raise ValueError(f"{where}: measure must be 'angle' or 'length', got {measure!r}")
        if "minus" in d and "relative_to" in d:
            raise ValueError(f"{where}: give minus (in opposition) or relative_to (the difference alone), not both")
        key = "relative_to" if "relative_to" in d else "minus"
        minus = d.get(key)
        if minus is not None and not (isinstance(minus, list) and len(minus) == 2 and all(isinstance(x, str) for x in minus)
                                      and measure == "angle"):
            raise ValueError(f"{where}: {key} must be [from_joint, to_joint] (an angle swing), got {minus!r}")
        return Detector(name, "swing", desc, None, 0.0, (seg[0], seg[1]), _vec(d.get("along", "x"), f"{where}: along"),
                        d.get("during"), floor, rel, joints=(seg[0], seg[1], *(minus or ())), measure=measure,
                        ends=bool(d.get("ends", False)),
                        reference=_vec(d["reference"], f"{where}: reference") if "reference" in d else None,
                        minus=(minus[0], minus[1]) if minus is not None else None, opposed=key == "minus",
                        rival=rival, rival_everywhere=everywhere, quadrature=quad, rhythm=rhythm)
    if kind == "travel":
        j = d.get("joint")
        sp = d.get("min_speed")
        if not isinstance(j, str) or not isinstance(sp, (int, float)):
            raise ValueError(f"{where}: a travel detector needs joint (a name) and min_speed (body heights/s)")
        ms = float(d.get("min_seconds", 0.0))
        return Detector(name, "travel", desc, None, ms, (j, j), _vec(d.get("along", "z"), f"{where}: along"),
                        None, float(sp), 0.0, joints=(j,))
    if kind == "step":
        j, ft, o, sp = d.get("joint"), d.get("foot"), d.get("other"), d.get("min_speed")
        if not all(isinstance(x, str) for x in (j, ft, o)) or not isinstance(sp, (int, float)):
            raise ValueError(f"{where}: a step detector needs joint (the one that moves), foot and other (the feet) "
                             "and min_speed (body heights/s)")
        return Detector(name, "step", desc, None, float(d.get("min_seconds", 0.0)), (ft, o),
                        _vec(d.get("along", "-z"), f"{where}: along"), None, float(sp), float(d.get("lift", 0.02)),
                        joints=(j, ft, o, str(d.get("hip", "hip"))))
    if kind == "stride":
        return _stride_detector(name, d, desc, where)
    raise ValueError(f"{where}: kind must be 'state', 'swing', 'travel', 'step' or 'stride', got {kind!r}")


def _stride_detector(name: str, d: Mapping[str, Any], desc: str, where: str) -> Detector:
    """A ``stride`` detector: ``joint`` (the knee), ``foot``, ``other`` (the other foot), ``along``, ``lift``
    (body heights the foot is above the other while lifted), ``min_travel`` (body heights of net travel
    along ``along``, relative to ``hip``, over one lift)."""
    j, ft, o, tr = d.get("joint"), d.get("foot"), d.get("other"), d.get("min_travel")
    if not all(isinstance(x, str) for x in (j, ft, o)) or not isinstance(tr, (int, float)) or tr < 0:
        raise ValueError(f"{where}: a stride detector needs joint (the one that travels), foot and other (the feet) "
                         "and min_travel (body heights, >= 0)")
    return Detector(name, "stride", desc, None, float(d.get("min_seconds", 0.0)), (ft, o),
                    _vec(d.get("along", "-z"), f"{where}: along"), None, float(tr), float(d.get("lift", 0.02)),
                    joints=(j, ft, o, str(d.get("hip", "hip"))))


def load_detectors(path: str | Path | None = None) -> DetectorSet:
    """Read detector definitions (TOML; default the shipped ``grammars/detectors.toml``).

    Raises ``ValueError`` naming the file and the detector at fault.
    """
    p = Path(path) if path is not None else DETECTORS_FILE
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{p}: {exc}") from None
    except OSError as exc:
        raise ValueError(f"{p}: cannot read: {exc.strerror or exc}") from None
    tables = data.get("detector", {})
    if not isinstance(tables, Mapping):
        raise ValueError(f"{p}: [detector.NAME] tables expected")
    raw: dict[str, dict] = {}
    order: list[tuple[str, dict, str]] = []
    for name, d in tables.items():
        if not isinstance(d, Mapping):
            raise ValueError(f"{p}: detector.{name} must be a table")
        if d.get("sided"):
            for side, full, body in expand(name, d):
                raw[full] = body
                order.append((full, body, f"{p}: detector.{name} ({side})"))
        else:
            raw[name] = dict(d)
            order.append((name, dict(d), f"{p}: detector.{name}"))
    dets = {name: _detector(name, body, raw, where) for name, body, where in order}
    for key in ("suppresses", "explains"):
        if key in data:  # the tables of motive 0.1's first detector files
            raise ValueError(f"{p}: [{key}] is no longer read here: each class says what it {key} in its own table "
                             f"({key} = [...] with {key}_why = \"the reason\", in library/classes.toml or your "
                             "library file)")
    unknown = sorted(set(data) - {"format", "detector"})
    if unknown:
        raise ValueError(f"{p}: unknown table {unknown[0]!r}; a detector file has format and [detector.NAME] tables")
    return DetectorSet(dets, str(p))


_DEFAULT: DetectorSet | None = None


def default_detectors() -> DetectorSet:
    """The shipped detectors (read once)."""
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = load_detectors()
    return _DEFAULT


# ---------------------------------------------------------------------------
# evaluation


_runs = run_bounds


def _dt(f: Features) -> float:
    """The median sample interval (seconds) of ``f`` (at least two samples)."""
    dt = f.cache.get("median-dt")
    if dt is None:
        dt = f.cache["median-dt"] = float(np.median(np.diff(f.times)))
    return dt


def gradient_parts(y: Array, t: Array, starts: NDArray[np.int64]) -> Array:
    """``np.gradient(y, t, axis=0)`` of each part of several laid end to end (``starts``: where each begins,
    every part at least two samples), all at once: element for element the same arithmetic as numpy's
    (second-order central differences inside, on evenly spaced parts numpy's scalar-spacing form,
    first-order differences at each part's two ends)."""
    N = t.shape[0]
    ends = np.append(starts[1:], N)
    dx = np.diff(t)                                             # dx[i] = t[i+1] - t[i]
    out = np.empty_like(y)
    if N > 2:
        dx1, dx2 = dx[:-1], dx[1:]
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # across the joins: overwritten below
            a = (-(dx2) / (dx1 * (dx1 + dx2)))[:, None]
            b = ((dx2 - dx1) / (dx1 * dx2))[:, None]
            c = (dx1 / (dx2 * (dx1 + dx2)))[:, None]
            out[1:-1] = a * y[:-2] + b * y[1:-1] + c * y[2:]
        even = np.array([bool((dx[s:e - 1] == dx[s]).all()) for s, e in zip(starts.tolist(), ends.tolist())])
        if even.any():
            first = np.repeat(dx[np.minimum(starts, N - 2)], ends - starts)
            inner = np.repeat(even, ends - starts)
            inner[starts] = False
            inner[ends - 1] = False
            k = np.flatnonzero(inner)
            out[k] = (y[k + 1] - y[k - 1]) / (2. * first[k])[:, None]
    out[starts] = (y[starts + 1] - y[starts]) / dx[starts][:, None]
    out[ends - 1] = (y[ends - 1] - y[ends - 2]) / dx[ends - 2][:, None]
    return out


def _speed(f: Features, joints: tuple[str, ...]) -> Array:
    """Largest speed of ``joints`` (body heights per second) at each sample, ``(T,)``."""
    t = f.times
    if t.size < 2 or not joints:
        return np.zeros(t.size)
    key = ("speed-of", joints)
    v = f.cache.get(key)
    if v is None:
        per = []
        for j in joints:
            s = f.cache.get(("joint-speed", j))
            if s is None:
                s = f.cache[("joint-speed", j)] = np.linalg.norm(np.gradient(f.positions_t(j), t, axis=0),
                                                                 axis=-1) / f.height
            per.append(s)
        v = f.cache[key] = per[0] if len(per) == 1 else np.maximum.reduce(per)
    return v


def _onset(speed: Array, lo: int, hi: int, t: Array) -> int:
    """Where the motion into the state at ``hi`` began: the last sample in ``[lo, hi]`` slower than 15% of
    the peak speed of the second before ``hi``, before that peak (``lo`` when there is none). A limb
    that enters the state as it comes to rest (a fast raise whose hand passes the shoulder at the end)
    began moving before its peak speed, not where it is already slowing down."""
    if hi <= lo:
        return hi
    w = speed[lo:hi + 1]
    close = np.nonzero(t[lo:hi + 1] >= t[hi] - 1.0)[0]
    if close.size == 0:
        return hi
    p = int(close[0] + np.argmax(w[close]))
    peak = float(w[p])
    if peak <= 1e-9:
        return hi
    quiet = np.nonzero(w[:p + 1] < 0.15 * peak)[0]
    return lo + int(quiet[-1]) if quiet.size else lo


def _offset(speed: Array, lo: int, hi: int, t: Array) -> int:
    """Where the motion out of the state at ``lo`` ended: the first sample in ``[lo, hi]`` slower than 15%
    of the peak speed of the second after ``lo``, after that peak (``hi`` when there is none): a limb
    that leaves the state as it starts to move comes to rest after its peak speed."""
    if hi <= lo:
        return lo
    w = speed[lo:hi + 1]
    close = np.nonzero(t[lo:hi + 1] <= t[lo] + 1.0)[0]
    if close.size == 0:
        return lo
    p = int(close[0] + np.argmax(w[close]))
    peak = float(w[p])
    if peak <= 1e-9:
        return lo
    quiet = np.nonzero(w[p:] < 0.15 * peak)[0]
    return lo + p + int(quiet[0]) if quiet.size else hi


def state_of(d: Detector, f: Features) -> NDArray[np.bool_]:
    """Per-sample state ``(T,)`` of a state or travel detector."""
    key = ("detector-state", d.name)
    st = f.cache.get(key)
    if st is not None:
        return st
    if d.kind == "stride":
        st = stride_state(d, f)
    elif d.kind == "step":
        t = f.times
        if t.size < 3:
            st = np.zeros(t.size, dtype=bool)
        else:
            knee, foot, other, hip = d.joints
            lifted = (f.positions_t(foot)[:, 1] - f.positions_t(other)[:, 1]) / f.height >= d.relative
            z = (f.positions_t(knee) - f.positions_t(hip)) @ np.asarray(d.along) / f.height
            dt = _dt(f)
            v = _smooth(np.gradient(z, t), max(1, int(round(0.1 / max(dt, 1e-6)))))
            st = lifted & (v >= d.floor)
    elif d.kind == "travel":
        t = f.times
        if t.size < 3:
            st = np.zeros(t.size, dtype=bool)
        else:
            # the velocity along ``along`` of the way the body faces at each moment (features.ahead)
            p = f.positions_t(d.segment[0])
            dt = _dt(f)
            v = np.gradient(p, t, axis=0)
            if d.segment[0] == f.body.root:
                v = ahead(v, f.yaw)  # the root keeps its travel in world axes; the other joints turn with the body
            v = v @ np.asarray(d.along) / f.height
            v = _smooth(v, max(1, int(round(0.5 / max(dt, 1e-6)))))
            st = v >= d.floor
    else:
        st = np.asarray(d.when.evaluate(f).state, dtype=bool)  # type: ignore[union-attr]
    f.cache[key] = st
    return st


def stride_state(d: Detector, f: Features) -> NDArray[np.bool_]:
    """Per-sample state ``(T,)`` of a ``stride`` detector: true over every lift of ``d``'s foot (at least
    ``d.relative`` body heights above the other foot) in which the knee's net travel along ``d.along``,
    relative to the hips (in the body frame, which turns with the way the body faces), from lift-off to
    set-down is at least ``d.floor`` body heights."""
    knee, foot, other, hip = d.joints
    lifted = (f.positions_t(foot)[:, 1] - f.positions_t(other)[:, 1]) / f.height >= d.relative
    z = (f.positions_t(knee) - f.positions_t(hip)) @ np.asarray(d.along) / f.height
    a, b = _runs(lifted)
    st = np.zeros(f.times.size, dtype=bool)
    if a.size == 0:
        return st
    ok = (z[b - 1] - z[a]) >= d.floor
    idx = np.arange(f.times.size)
    # sample k is inside run r when a[r] <= k < b[r]; runs do not overlap
    r = np.searchsorted(a, idx, side="right") - 1
    inside = (r >= 0) & (idx < b[np.clip(r, 0, None)])
    st[inside] = ok[r[inside]]
    return st


def _state_runs(d: Detector, f: Features) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """:func:`run_bounds` of :func:`state_of` (kept: a state is also the gate of swings)."""
    key = ("detector-runs", d.name)
    r = f.cache.get(key)
    if r is None:
        r = f.cache[key] = _runs(state_of(d, f))
    return r


def state_events(d: Detector, f: Features, assume_entry: float | None = None) -> list[Event]:
    """Events of a state detector on ``f`` (see the module docstring)."""
    t = f.times
    T = t.size
    if T == 0:
        return []
    a_s, b_s = _state_runs(d, f)
    if a_s.size == 0:
        return []
    speed = _speed(f, d.joints)
    edges = f.cache.get("sample-edges")
    if edges is None:
        edges = f.cache["sample-edges"] = np.concatenate([[t[0]], 0.5 * (t[1:] + t[:-1]), [t[-1]]])
    out: list[Event] = []
    prev_end = 0
    for k, (a, b) in enumerate(zip(a_s.tolist(), b_s.tolist())):
        nxt = int(a_s[k + 1]) if k + 1 < a_s.size else T - 1
        if a > 0:
            s = _onset(speed, prev_end, a, t)
            out.append(Event(d.name + "+", float(min(t[s], edges[a])), float(edges[a]), 1.0, d.name))
        elif assume_entry is not None:
            out.append(Event(d.name + "+", float(t[0]), float(t[0]), float(assume_entry), d.name))
        dur = (math.inf if b == T else float(edges[b] - edges[a]))
        if d.still > 0 and b < T and _longest_quiet(speed[a:b] < d.still, edges[a:b + 1]) < 0.5 * d.min_seconds - 1e-9:
            dur = 0.0  # passed through, never at rest in it
        if dur >= d.min_seconds - 1e-9:
            out.append(Event(d.name, float(edges[a]), float(t[-1] if b == T else edges[b]), 1.0, d.name,
                             float(edges[b] - edges[a]) if b < T else float(t[-1] - edges[a])))
        if b < T:
            e = _offset(speed, b, nxt, t)
            out.append(Event(d.name + "-", float(edges[b]), float(max(t[e], edges[b])), 1.0, d.name))
        prev_end = b
    return out


def _longest_quiet(quiet: NDArray[np.bool_], edges: Array) -> float:
    """Seconds of the longest run of ``quiet`` samples ``(n,)`` (sample ``k`` lasting ``edges[k]`` to ``edges[k + 1]``)."""
    a, b = _runs(quiet)
    return float(np.max(edges[b] - edges[a])) if a.size else 0.0


#: The moving-average kernels of :func:`_smooth` by width.
_KERNELS: dict[int, Array] = {}


def _smooth(x: Array, width: int) -> Array:
    if width <= 1 or x.size < 3:
        return x
    k = _KERNELS.get(width)
    if k is None:
        if len(_KERNELS) > 64:
            _KERNELS.clear()
        k = _KERNELS[width] = np.ones(width) / width
    pad = width // 2
    xp = np.empty(x.size + width - 1)   # x, its first value repeated before it and its last after
    xp[:pad] = x[0]
    xp[pad:pad + x.size] = x
    xp[pad + x.size:] = x[-1]
    return np.convolve(xp, k, mode="valid")


def _turning_points(s: Array, hyst: float, ends: bool = False) -> NDArray[np.int64]:
    """Indices of alternating extrema of ``s`` with prominence at least ``hyst``.

    The ends of ``s`` are included only with ``ends`` (when the signal moved
    at least ``hyst`` away from them): for a wave the arrival into the
    stretch is not a swing, for a nod the dip from the start is.
    """
    if s.size < 3 or hyst <= 0 or float(s.max()) - float(s.min()) < hyst:
        # (no extremum is more prominent than the signal's range, and the ends need that range too)
        return np.zeros(0, dtype=np.int64)
    hi = find_peaks(s, hyst)
    lo = find_peaks(-s, hyst)
    idx = np.concatenate([hi, lo])
    kind = np.concatenate([np.ones(hi.size, np.int8), -np.ones(lo.size, np.int8)])
    order = np.argsort(idx, kind="stable")
    idx, kind = idx[order], kind[order]
    if idx.size:
        # consecutive extrema of the same kind: keep the most extreme of each group
        grp = np.concatenate([[0], np.cumsum(kind[1:] != kind[:-1])])
        val = s[idx] * kind
        best = np.lexsort((-val, grp))
        first = np.concatenate([[True], grp[best][1:] != grp[best][:-1]])
        keep = np.sort(best[first])
        idx, kind = idx[keep], kind[keep]
    if not ends:
        return idx.astype(np.int64)
    if idx.size == 0:
        lo_i, hi_i = int(np.argmin(s)), int(np.argmax(s))
        if s[hi_i] - s[lo_i] < hyst:
            return np.zeros(0, dtype=np.int64)
        idx = np.array([i for i in sorted({lo_i, hi_i}) if 0 < i < s.size - 1], dtype=np.int64)
    head = [0] if (idx.size == 0 or idx[0] > 0) and abs(s[idx[0] if idx.size else -1] - s[0]) >= hyst else []
    tail = [s.size - 1] if idx.size and idx[-1] < s.size - 1 and abs(s[idx[-1]] - s[-1]) >= hyst else []
    return np.array(head + idx.tolist() + tail, dtype=np.int64)


def _axes(d: Detector) -> tuple[Array, Array | None]:
    """``d.along`` and ``d.reference`` as arrays (made once per detector)."""
    v = d.__dict__.get("_axes")
    if v is None:
        v = (np.asarray(d.along), None if d.reference is None else np.asarray(d.reference))
        object.__setattr__(d, "_axes", v)
    return v


def _segment_angle(d: Detector, u: Array, n: Array) -> Array:
    """Degrees ``(T,)`` of segment vectors ``u`` ``(T, 3)`` (lengths ``n``) towards ``d.along``: from
    ``d.reference`` in their plane when given (monotone over half a turn, for swings that pass the
    horizontal), else ``asin(u . along / n)``."""
    along, reference = _axes(d)
    if reference is not None:
        return np.degrees(np.arctan2(u @ along, u @ reference))
    c = (u @ along) / np.where(n < 1e-12, 1.0, n)
    return np.degrees(np.arcsin(np.minimum(np.maximum(c, -1.0), 1.0)))   # (np.clip's values)


def swing_signal(d: Detector, f: Features) -> Array:
    """The swing signal of ``d``, ``(T,)``, smoothed over ~0.08 s.

    ``asin(u . along)`` in degrees for the segment's unit direction ``u``; with
    a ``reference`` axis ``atan2(u . along, u . reference)`` (the angle from
    that axis, monotone over half a turn, for swings that pass the
    horizontal); with ``measure = "length"`` the segment's length in body heights; with
    ``minus`` (or ``relative_to``) the difference of the two segments' angles.
    """
    key = ("swing-signal", d.name)
    s = f.cache.get(key)
    if s is not None:
        return s
    a, b = d.segment
    u = f.positions_t(b) - f.positions_t(a)
    n = np.linalg.norm(u, axis=-1)
    if d.measure == "length":
        s = n / f.height
    else:
        s = _segment_angle(d, u, n)
        if d.minus is not None:
            v = f.positions_t(d.minus[1]) - f.positions_t(d.minus[0])
            s = s - _segment_angle(d, v, np.linalg.norm(v, axis=-1))
    t = f.times
    if t.size > 2:
        dt = _dt(f)
        s = _smooth(s, max(1, int(round(0.08 / max(dt, 1e-6)))))
    f.cache[key] = s
    return s


#: Smallest share of a swing of one limb against the other (``minus``) that each limb makes.
OPPOSED_SHARE = 0.2


def _opposed(d: Detector, f: Features, idx: NDArray[np.int64]) -> NDArray[np.bool_]:
    """For a ``minus`` swing detector: whether each swing between consecutive turning points ``idx``
    (sample indices, ``(K,)``) is made by both limbs moving in opposite directions, each at least
    :data:`OPPOSED_SHARE` of the swing, ``(K - 1,)``. One arm swinging while the other hangs still
    (a one-hand wave) changes the difference as much, but is no opposition."""
    ang = []
    for a, b in (d.segment, d.minus):
        u = f.positions_t(b)[idx] - f.positions_t(a)[idx]
        ang.append(np.diff(_segment_angle(d, u, np.linalg.norm(u, axis=-1))))
    da, db = ang
    total = np.abs(da - db)
    return (da * db < 0) & (np.minimum(np.abs(da), np.abs(db)) >= OPPOSED_SHARE * total)


#: Largest ratio between the durations, and between the amplitudes, of the swings of one rhythm.
RHYTHM_SPREAD = 1.5


def _rhythmic(amp: Array, dur: Array, conf: Array, count: int) -> NDArray[np.bool_]:
    """Which swings ``(K,)`` belong to a rhythm: a run of at least ``count`` consecutive swings, each at
    least a candidate (``conf >= 0.5``), in which every duration and every amplitude is within a factor
    :data:`RHYTHM_SPREAD` of every other (one pace and one size)."""
    K = amp.size
    if count < 3 or K < count:
        return np.zeros(K, dtype=bool)
    # windows of `count` consecutive swings; a swing is rhythmic when some window holding it is
    w = np.lib.stride_tricks.sliding_window_view
    A, D, C = w(amp, count), w(dur, count), w(conf, count)
    ok = ((A.max(axis=1) <= RHYTHM_SPREAD * A.min(axis=1)) & (D.max(axis=1) <= RHYTHM_SPREAD * D.min(axis=1))
          & (C.min(axis=1) >= 0.5))
    return np.convolve(ok.astype(np.int64), np.ones(count, dtype=np.int64)) > 0


def _ranges(x: Array, tp: NDArray[np.int64]) -> Array:
    """``max - min`` of ``x`` ``(T,)`` between each pair of consecutive indices ``tp`` (inclusive), ``(K - 1,)``."""
    lo, hi = int(tp[0]), int(tp[-1])
    seg = x[lo: hi + 1]
    at = tp[:-1] - lo
    # each stretch [tp[k], tp[k+1]] includes its end: reduce over the samples up to (not including) the
    # next start, then fold in the end sample
    mx = np.maximum(np.maximum.reduceat(seg[:-1], at), x[tp[1:]])
    mn = np.minimum(np.minimum.reduceat(seg[:-1], at), x[tp[1:]])
    return mx - mn


def _swing_turns(d: Detector, seg: Array) -> tuple[NDArray[np.int64], float]:
    """Turning points of swing detector ``d`` in ``seg`` (one gated stretch of its signal), and the hysteresis
    they were found with, ``max(floor, relative * largest swing)``; fewer than two: no swing."""
    tp = _turning_points(seg, 0.5 * d.floor, d.ends)
    if tp.size < 2:
        return tp, d.floor
    first = np.abs(np.diff(seg[tp]))
    # the movement's own scale from its inner swings: the first and last of three or more may be
    # the limb still arriving into the stretch or already leaving it (a hand tilting as it rises)
    biggest = float(np.max(first[1:-1] if first.size >= 3 else first))
    hyst = max(d.floor, d.relative * biggest)
    if hyst != d.floor:  # (at the floor: the turning points just found)
        tp = _turning_points(seg, 0.5 * hyst, d.ends)
    return tp, hyst


def _stretch_turns(d: Detector, f: Features, a: int, b: int) -> tuple[NDArray[np.int64], float]:
    """:func:`_swing_turns` of ``d``'s signal over samples ``a:b`` of ``f``, kept in ``f.cache``: a detector and
    its ``quadrature`` partner each need the other's turning points over the same stretch."""
    key = ("swing-turns", d.name, a, b)
    got = f.cache.get(key)
    if got is None:
        got = f.cache[key] = _swing_turns(d, swing_signal(d, f)[a:b])
    return got


def _in_quadrature(tp: NDArray[np.int64], other: NDArray[np.int64]) -> NDArray[np.bool_]:
    """For each swing between turning points ``tp[k]`` and ``tp[k + 1]``: whether a turning point of the other
    component (``other``, sorted sample indices) falls in the swing's middle half."""
    lo = tp[:-1] + 0.25 * (tp[1:] - tp[:-1])
    hi = tp[1:] - 0.25 * (tp[1:] - tp[:-1])
    if other.size == 0:
        return np.zeros(lo.size, dtype=bool)
    k = np.searchsorted(other, lo, side="left")
    return (k < other.size) & (other[np.minimum(k, other.size - 1)] <= hi)


def swing_events(d: Detector, f: Features, gate: NDArray[np.bool_] | None, rival: Detector | None = None,
                 rival_gate: NDArray[np.bool_] | None = None, quad: Detector | None = None, *,
                 gate_runs: tuple[NDArray[np.int64], NDArray[np.int64]] | None = None) -> list[Event]:
    """Swing events of ``d`` on ``f`` within the samples where ``gate`` holds (see the module docstring).

    With ``rival`` (``d.rival``'s detector; its gate ``rival_gate``, ``(T,)``, ``None``: always), a swing
    throughout which the rival's gate also holds counts only when it is at least as large as the rival's
    signal moves over the same time (its range, degrees, between the swing's turning points), each in
    units of its own detector's floor: where both movements could be made, the larger of the two, against
    what that plane moves by incidentally, decides what the segment is doing. With ``d.rival_everywhere``
    the same holds for a swing outside the rival's gate when the rival's signal moves by at least its floor
    over it (below that floor, that plane's incidental movement). With ``d.rhythm``, the
    candidates of a rhythm (:func:`_rhythmic`) count in full.

    With ``quad`` (``d.quadrature``'s detector) a swing counts only when ``quad``'s own turning points (found
    in the same stretch, with its own floor and relative hysteresis) put one in the swing's middle half. ``gate_runs``:
    :func:`run_bounds` of ``gate``, when known."""
    t = f.times
    if t.size < 3:
        return []
    if gate_runs is None:
        gate_runs = _runs(np.ones(t.size, dtype=bool) if gate is None else gate)
    runs = [(int(a), int(b)) for a, b in zip(*gate_runs) if b - a >= 3]
    if not runs:
        return []
    s = swing_signal(d, f)
    r_sig = swing_signal(rival, f) if rival is not None else s
    out: list[Event] = []
    for a, b in runs:
        seg = s[a:b]
        tp, hyst = _stretch_turns(d, f, a, b) if quad is not None else _swing_turns(d, seg)
        if tp.size < 2:
            continue
        amp = np.abs(np.diff(seg[tp]))
        conf = np.minimum(1.0, amp / hyst)
        if d.minus is not None and d.opposed:
            conf = np.where(_opposed(d, f, a + tp), conf, 0.0)
        if rival is not None:
            contest = np.ones(tp.size - 1, dtype=bool)
            if rival_gate is not None:  # the rival's gate held from each swing's start to its end
                out_of = np.concatenate([[0], np.cumsum(~rival_gate[a:b])])
                contest = out_of[tp[1:] + 1] == out_of[tp[:-1]]
            r_range = _ranges(r_sig[a:b], tp)
            lost = amp / d.floor < r_range / rival.floor
            if d.rival_everywhere:  # outside the rival's gate: only to a movement of the rival's own size
                contest = contest | (r_range >= rival.floor)
            conf = np.where(contest & lost, 0.0, conf)
        if d.rhythm:
            conf = np.where(_rhythmic(amp, np.diff(t[a + tp]), conf, d.rhythm), 1.0, conf)
        if quad is not None:
            conf = np.where(_in_quadrature(tp, _stretch_turns(quad, f, a, b)[0]), conf, 0.0)
        for k in np.nonzero(conf >= 0.5)[0].tolist():
            out.append(Event(d.name, float(t[a + tp[k]]), float(t[a + tp[k + 1]]), float(conf[k]), d.name,
                             float(amp[k])))
    return out


def per_sample(c: Any) -> bool:
    """Whether a criterion's state at a sample depends on that sample alone (hysteresis aside): no ``when``,
    no speed, in it or in its parts. Such states can be evaluated on many movements at once."""
    if getattr(c, "when", None) is not None:
        return False
    if isinstance(c, (AllOf, AnyOf)):
        return all(per_sample(x) for x in c.of)
    if isinstance(c, Not):
        return per_sample(c.of)
    return isinstance(c, (JointAngle, OrientationNear, SegmentDirection, Relation))


def _needed(detectors: DetectorSet, names: set[str] | None) -> set[str] | None:
    """``names`` and the gates their swing detectors need (``None``: all)."""
    if names is None:
        return None
    key = ("needed", frozenset(names))
    need = detectors.plans.get(key)  # type: ignore[assignment]
    if need is None:
        need = set(names)
        for n in list(need):
            d = detectors.detectors.get(n)
            if d is not None and d.during:
                need.add(d.during)
        need = detectors.plans[key] = frozenset(need)  # type: ignore[index,assignment]
    return need


def _prepare(f: Features, detectors: DetectorSet, need: set[str] | None) -> list[tuple[Detector, NDArray[np.bool_]]]:
    """The state detectors whose conditions are :func:`per_sample` and their states on ``f``, evaluated
    together (:class:`~motive.recognition.criteria.StatePlan`)."""
    key = None if need is None else frozenset(need)
    plan = detectors.plans.get(key)
    if plan is None:
        dets = [d for d in detectors if d.kind == "state" and (need is None or d.name in need) and per_sample(d.when)]
        plan = detectors.plans[key] = (dets, StatePlan([d.when for d in dets]))  # type: ignore[misc]
    return list(zip(plan[0], plan[1].states(f)))


#: Most samples :func:`detect_many` lays end to end at once (bounds the memory of a batch's states).
BATCH_SAMPLES = 200_000
#: Most elements (joints times coordinates times samples) of the joints' speeds worked out at once.
_PIECE = 1 << 17


def detect_many(fs: list[Features], detectors: DetectorSet, names: set[str] | None = None, *,
                assume_entry: float | None = None) -> list[dict[str, list[Event]]]:
    """:func:`detect` on each of several movements' features, the per-sample states of all of them at once.

    The movements on one body are laid end to end (:meth:`Features.concatenate`;
    at most :data:`BATCH_SAMPLES` samples at a time) and every state detector whose condition
    is :func:`per_sample` is evaluated once over all their samples; its
    states, cut back per movement, are what :func:`state_of` then finds. The
    rest (runs, swings, onsets) is per movement. A single movement is a batch of one.
    """
    need = _needed(detectors, names)
    groups: list[list[Features]] = []
    open_: dict[int, list[Features]] = {}  # the group of each body being filled
    for f in fs:
        g = open_.get(id(f.body))
        if g is None or sum(len(x) for x in g) + len(f) > BATCH_SAMPLES:
            g = open_[id(f.body)] = []
            groups.append(g)
        g.append(f)
    for group in groups:
        whole = Features.concatenate(group)  # one movement: itself
        dets = []
        for d, state in _prepare(whole, detectors, need):
            dets.append(d)
            for f, st in zip(group, whole.split(state)):
                f.cache.setdefault(("detector-state", d.name), st)
        joints = sorted({j for d in detectors if d.kind != "swing" and (need is None or d.name in need)
                         for j in d.joints})
        if joints and all(len(f) >= 2 for f in group):
            # the joints' speeds, which time the states' onsets and offsets: all joints at once, as
            # :func:`_speed` takes them one by one (a column each of one gradient)
            N = len(whole)
            starts = whole.starts if whole.starts is not None else np.zeros(1, dtype=np.int64)
            per = max(1, _PIECE // (3 * N))  # joints at once (a long recording's one at a time)
            for i in range(0, len(joints), per):
                js = joints[i:i + per]
                P = np.stack([whole.positions_t(j) for j in js], axis=1).reshape(N, 3 * len(js))
                V = np.linalg.norm(gradient_parts(P, whole.times, starts).reshape(N, len(js), 3), axis=-1) / whole.height
                for f, x in zip(group, whole.split(V)):
                    for k, j in enumerate(js):
                        f.cache.setdefault(("joint-speed", j), x[:, k])
    return [detect(f, detectors, names, assume_entry=assume_entry) for f in fs]


def detect(f: Features, detectors: DetectorSet, names: set[str] | None = None, *,
           assume_entry: float | None = None) -> dict[str, list[Event]]:
    """Every event of every detector (or those in ``names``, and the gates they need) on ``f``.

    ``assume_entry``: when given, a state the first sample is already inside
    gets an entry event at the first sample with that confidence (for
    captures, whose first frame need not be where the movement began).

    Returns
    -------
    dict
        ``detector name -> events`` in time order.
    """
    need = _needed(detectors, names)
    out: dict[str, list[Event]] = {}
    for d in detectors:
        if need is not None and d.name not in need:
            continue
        if d.kind != "swing":
            out[d.name] = state_events(d, f, assume_entry)
        else:
            gate = state_of(detectors[d.during], f) if d.during is not None else None
            rival = detectors[d.rival] if d.rival is not None else None
            rival_gate = state_of(detectors[rival.during], f) if rival is not None and rival.during is not None else None
            quad = detectors[d.quadrature] if d.quadrature is not None else None
            out[d.name] = swing_events(d, f, gate, rival, rival_gate, quad,
                                       gate_runs=_state_runs(detectors[d.during], f) if d.during is not None else None)
    return out
