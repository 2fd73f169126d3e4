"""Gesture generators: one builder per label, seeded, varied the way people vary.

Every builder writes a gesture onto a :class:`~.timeline.Timeline` from a
start time and returns its end time; the gesture starts and ends at rest, so
gestures written one after another make a recording
(:mod:`.recordings`). :func:`generate` writes one gesture alone and returns
it as a :class:`Generated` (label, closed super movement, initial pose,
body, the parameters drawn).

Variation (drawn by :func:`draw_params`, each can be fixed by the caller):

* ``amplitude`` 0.3-1.5: the size of swings, strokes and claps (a wave by the
  elbow swings the forearm ``40 deg * amplitude`` peak to peak), and where in
  its height band a held hand ends (higher or further for a larger one);
* ``height`` ``chest`` / ``shoulder`` / ``overhead``: the wrist's height
  relative to the shoulder, in body heights (:data:`HEIGHT_BANDS`);
* ``speed`` 0.3-3 (log-uniform; 0.6-1.6 for walking and running): every
  duration is divided by it;
* ``joint`` for waves: ``elbow`` (the forearm swings side to side),
  ``wrist`` (the hand flaps 50-75 deg with the forearm nearly still and the
  hand below the shoulder), ``shoulder`` (the whole arm swings) or ``tired``
  (5-10 deg at wrist and elbow together); for beckoning ``elbow`` or
  ``wrist``;
* ``second`` for two-handed waves: the other hand's amplitude as a fraction
  (one hand often moves much less), and ``phase`` ``mirror`` or ``parallel``;
* ``jitter_deg`` 1-2: every target is off by up to that much, and held poses
  tremble by it;
* ``fidgets`` 0-2: inserted unrelated movements (the other arm shifts, the
  weight shifts, a hesitation in the middle of a wave);
* ``body``: one of :data:`.bodies.BODY_NAMES`.

Angles in the parameters are degrees (they are a report, readable in JSON);
inside, radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np
from numpy.typing import NDArray

from .. import rotation as R
from .._text import plural
from ..body import Body, Pose
from ..movement import SuperMovement
from .arms import (arm_for_height, arm_lengths, arm_pose, arm_to_point, direction, leg_pose, midline_out, palm_twist,
                   shoulder_height)
from .bodies import BODY_NAMES, body_named
from .timeline import Timeline

__all__ = ["GESTURES", "HARD_NEGATIVES", "LABELS", "HEIGHTS", "HEIGHT_BANDS", "WAVE_JOINTS", "Generated",
           "draw_params", "build", "generate", "BUILDERS"]

Array = NDArray[np.float64]

GESTURES: tuple[str, ...] = ("raise_right_hand", "raise_left_hand", "raise_both_hands",
                             "wave_right_hand", "wave_left_hand", "wave_both_hands")
HARD_NEGATIVES: tuple[str, ...] = ("guide_right_hand", "guide_left_hand", "point_right", "point_left", "beckon",
                                   "clap", "walk_arm_swing", "run_arm_swing", "walk_backwards", "boxing_guard",
                                   "punch", "slash", "scratch_head", "drink")
#: Every label a generator exists for; ``rest`` is standing with everyday small movements.
LABELS: tuple[str, ...] = GESTURES + HARD_NEGATIVES + ("rest",)
HEIGHTS: tuple[str, ...] = ("chest", "shoulder", "overhead")
#: Wrist height minus shoulder height at the held or swinging pose, in body heights.
HEIGHT_BANDS: dict[str, tuple[float, float]] = {"chest": (-0.19, -0.07), "shoulder": (-0.03, 0.08),
                                                "overhead": (0.18, 0.33)}
WAVE_JOINTS: tuple[str, ...] = ("elbow", "wrist", "shoulder", "tired")

_DEG = math.pi / 180.0
_UP = np.array([0.0, 1.0, 0.0])
_FWD = np.array([0.0, 0.0, 1.0])
_OUT = np.array([1.0, 0.0, 0.0])


@dataclass(frozen=True)
class Generated:
    """One generated movement and its ground truth.

    Attributes
    ----------
    label : str
        One of :data:`LABELS`.
    movement : SuperMovement
        Closed; starts and ends near the rest pose.
    initial : Pose
        The pose it starts from (the rest pose).
    body : Body
    params : dict
        What was drawn (degrees, seconds, factors), JSON-serialisable.
    """

    label: str
    movement: SuperMovement
    initial: Pose
    body: Body
    params: dict = field(default_factory=dict)

    def trajectory(self, rate: float = 60.0):
        """The movement sampled on its body at ``rate`` Hz (:func:`motive.kinematics.sample`)."""
        from ..kinematics import sample

        return sample(self.movement, self.body, rate=rate, initial=self.initial)


# ---------------------------------------------------------------------------
# parameters


def _u(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(rng.uniform(lo, hi))


def _side(label: str) -> str:
    if "both" in label:
        return "both"
    return "left" if "left" in label else "right"


_SPEED = {"walk_arm_swing": (0.6, 1.6), "run_arm_swing": (0.6, 1.6), "walk_backwards": (0.6, 1.6)}
_HEIGHTS = {
    "raise": HEIGHTS, "wave": HEIGHTS, "guide": ("chest", "shoulder"), "point": HEIGHTS,
    "punch": ("chest", "shoulder"),
}


def _family(label: str) -> str:
    return label.split("_")[0]


def draw_params(label: str, rng: np.random.Generator, **fixed: Any) -> dict:
    """Draw the variation of one ``label``; keys given in ``fixed`` are kept as given.

    See the module docstring for the keys and their ranges.
    """
    if label not in LABELS:
        raise KeyError(f"unknown label {label!r}; expected one of {', '.join(LABELS)}")
    fam = _family(label)
    lo, hi = _SPEED.get(label, (0.3, 3.0))
    p: dict[str, Any] = {
        "label": label,
        "body": str(rng.choice(BODY_NAMES)),
        "speed": float(math.exp(rng.uniform(math.log(lo), math.log(hi)))),
        "amplitude": _u(rng, 0.3, 1.5),
        "jitter_deg": _u(rng, 1.0, 2.0),
        "fidgets": int(rng.integers(0, 3)),
    }
    heights = _HEIGHTS.get(fam)
    if heights:
        p["height"] = str(rng.choice(heights))
    if fam == "wave":
        p["joint"] = str(rng.choice(WAVE_JOINTS))
        p["cycles"] = int(rng.integers(2, 6))
        if label == "wave_both_hands":
            p["joint2"] = p["joint"] if rng.random() < 0.6 else str(rng.choice(WAVE_JOINTS))
            p["second"] = _u(rng, 0.15, 0.4) if rng.random() < 0.5 else _u(rng, 0.4, 1.0)
            p["phase"] = str(rng.choice(("mirror", "parallel")))
    elif label == "beckon":
        p["joint"] = str(rng.choice(("elbow", "wrist")))
        p["cycles"] = int(rng.integers(2, 5))
    elif label in ("clap", "scratch_head"):
        p["cycles"] = int(rng.integers(3, 8))
    elif label in ("walk_arm_swing", "run_arm_swing", "walk_backwards"):
        p["cycles"] = int(rng.integers(3, 7))
    elif label == "punch":
        p["cycles"] = int(rng.integers(1, 4))
    elif label == "slash":
        p["cycles"] = int(rng.integers(1, 3))
    if label in ("point_right", "point_left", "beckon", "punch", "slash", "scratch_head", "drink", "rest"):
        p.setdefault("side", "left" if "left" in label else ("right" if "right" in label else
                                                              str(rng.choice(("right", "left"), p=(0.7, 0.3)))))
    unknown = set(fixed) - set(p) - {"height", "joint", "joint2", "second", "phase", "cycles", "side", "seconds"}
    if unknown:
        raise KeyError(f"{label}: unknown {plural('parameter', len(unknown))} {sorted(unknown)}")
    p.update(fixed)
    if "height" in p and p["height"] not in HEIGHTS:
        raise ValueError(f"{label}: height must be one of {HEIGHTS}, got {p['height']!r}")
    if "joint" in p and fam == "wave" and p["joint"] not in WAVE_JOINTS:
        raise ValueError(f"{label}: joint must be one of {WAVE_JOINTS}, got {p['joint']!r}")
    if not 0.05 <= float(p["speed"]) <= 20:
        raise ValueError(f"{label}: speed must be in [0.05, 20], got {p['speed']!r}")
    return p


# ---------------------------------------------------------------------------
# helpers


class _Ctx:
    """What a builder needs: the timeline, the rng, the parameters."""

    def __init__(self, tl: Timeline, rng: np.random.Generator, p: dict):
        self.tl, self.rng, self.p, self.body = tl, rng, p, tl.body
        self.frac = float(np.clip((p["amplitude"] - 0.3) / 1.2, 0.0, 1.0))

    def d(self, lo: float, hi: float | None = None) -> float:
        """A duration: ``lo`` (or drawn in ``[lo, hi]``) seconds at speed 1, divided by the speed."""
        base = lo if hi is None else _u(self.rng, lo, hi)
        return base / float(self.p["speed"])

    def u(self, lo: float, hi: float) -> float:
        return _u(self.rng, lo, hi)

    def wrist_height(self, height: str | None = None, frac: float | None = None) -> float:
        """Metres above the shoulder for a height band (``frac`` 0 bottom, 1 top; default the amplitude's)."""
        lo, hi = HEIGHT_BANDS[height or self.p["height"]]
        hi = min(hi, 0.29) if (height or self.p["height"]) == "overhead" else hi  # within every body's reach
        f = self.frac if frac is None else frac
        return (lo + (0.15 + 0.7 * f) * (hi - lo)) * self.body.height


def _rest(side: str) -> dict[str, Array]:
    return {f"{side}_{j}": R.identity() for j in ("shoulder", "elbow", "wrist")}


def _arms_rest(*sides: str) -> dict[str, Array]:
    out: dict[str, Array] = {}
    for s in sides:
        out.update(_rest(s))
    return out


def natural_bend(u: Array) -> Array:
    """The way an elbow bends with no humeral twist: the rest pose's forward carried by the shortest swing onto ``u``."""
    u = np.asarray(u, dtype=np.float64) / np.linalg.norm(u)
    down = np.array([0.0, -1.0, 0.0])
    c = float(np.dot(down, u))
    if c > 1 - 1e-9:
        return _FWD.copy()
    if c < -1 + 1e-9:
        return -_FWD.copy()
    q = R.quat(math.acos(c), np.cross(down, u))
    return R.rotate(q, _FWD)


def _bent(u: Array, flex: float, bend: Array | None = None) -> Array:
    """The forearm's direction for upper arm ``u`` and elbow flexion ``flex`` (radians) towards ``bend``."""
    b = natural_bend(u) if bend is None else bend
    w = b - np.dot(b, u) * u
    w = w / np.linalg.norm(w)
    return math.cos(flex) * u + math.sin(flex) * w


def _rot(v: Array, axis: Array, angle: float) -> Array:
    return R.rotate(R.quat(angle, axis / np.linalg.norm(axis)), v)


def _other(side: str) -> str:
    return "left" if side == "right" else "right"


def _fidget(c: _Ctx, t_lo: float, t_hi: float, free_sides: tuple[str, ...], trunk: bool = True) -> None:
    """One inserted fidget somewhere in ``[t_lo, t_hi]``: the free arm shifts, or the weight shifts."""
    tl, rng = c.tl, c.rng
    kinds = [k for k, ok in (("arm", bool(free_sides)), ("weight", trunk)) if ok]
    if not kinds or t_hi - t_lo < 0.6:
        return
    kind = str(rng.choice(kinds))
    dur = min(_u(rng, 0.4, 1.0), (t_hi - t_lo) / 2)
    start = _u(rng, t_lo, t_hi - 2 * dur)
    if kind == "arm":
        side = str(rng.choice(free_sides))
        joint = f"{side}_elbow" if rng.random() < 0.6 else f"{side}_shoulder"
        if tl.free_at(joint) > start:
            return
        ang = _u(rng, 8, 25) * _DEG
        ax = -_OUT if joint.endswith("elbow") else np.array([-1.0, 0.0, _u(rng, -0.5, 0.5)])
        q0 = tl.orientation(joint)
        tl.move(joint, start, R.qmul(q0, R.quat(ang, ax)), dur)
        tl.move(joint, start + dur, q0, dur)
    else:
        if tl.free_at("spine") > start:
            return
        s = 1.0 if rng.random() < 0.5 else -1.0
        q0 = tl.orientation("spine")
        tl.move("spine", start, R.qmul(q0, R.quat(_u(rng, 2, 4) * _DEG, np.array([0.0, 0.0, s]))), dur)
        tl.move("spine", start + dur, q0, dur)


def _fidgets(c: _Ctx, t_lo: float, t_hi: float, free_sides: tuple[str, ...], trunk: bool = True) -> None:
    for _ in range(int(c.p.get("fidgets", 0))):
        _fidget(c, t_lo, t_hi, free_sides, trunk)


def _pose(c: _Ctx, side: str, upper: Array, forearm: Array, palm: Array = _FWD, wrist_flex: float = 0.0) -> dict[str, Array]:
    flex = min(math.acos(float(np.clip(np.dot(upper, forearm), -1, 1))), 148 * _DEG)  # the elbow's reach
    pr = palm_twist(side, upper, forearm, flex, palm)
    return arm_pose(side, upper, forearm, flex, pr, wrist_flex)


def _oscillate(c: _Ctx, t: float, plans: list[dict], n_half: int, half: float, pause_at: int | None = None,
               pause: float = 0.0) -> float:
    """Swing every plan between its ``a`` and ``b`` poses ``n_half`` times, from and back to ``center``.

    Each plan is ``{"center": pose, "a": pose, "b": pose}`` (dicts of joint
    to orientation). Returns the end time.
    """
    tl = c.tl
    # centre -> a, then alternate
    t = tl.pose(t, {k: v for pl in plans for k, v in pl["a"].items()}, half * 0.6)
    for k in range(1, n_half):
        if pause_at is not None and k == pause_at and pause > 0:
            t = tl.hold([j for pl in plans for j in pl["a"]], t, pause)
        key = "b" if k % 2 == 1 else "a"
        t = tl.pose(t, {j: v for pl in plans for j, v in pl[key].items()}, half)
    return tl.pose(t, {j: v for pl in plans for j, v in pl["center"].items()}, half * 0.6)


# ---------------------------------------------------------------------------
# raises


def _raise_pose(c: _Ctx, side: str, height: str, frac: float) -> dict[str, Array]:
    h = c.wrist_height(height, frac)
    if height == "chest":
        elev, plane, heading = c.u(15, 40), c.u(0, 40), c.u(-10, 30)
    elif height == "shoulder":
        elev, plane, heading = c.u(45, 80), c.u(10, 70), c.u(0, 40)
    else:
        elev, plane, heading = c.u(140, 170), c.u(0, 60), c.u(0, 40)
    pose, f = arm_for_height(c.body, side, h, elev * _DEG, plane * _DEG, heading * _DEG)
    u = direction(elev * _DEG, plane * _DEG)
    # a hand held up in front of the chest is bent up at the wrist, palm forward
    wf = -c.u(20, 45) * _DEG if height == "chest" else -c.u(0, 15) * _DEG
    return _pose(c, side, u, f, palm=np.array([-0.2, 0.0, 1.0]), wrist_flex=wf)


def _raise(c: _Ctx, t0: float, sides: tuple[str, ...]) -> float:
    tl, p = c.tl, c.p
    poses = {}
    for s in sides:
        poses.update(_raise_pose(c, s, p["height"], float(np.clip(c.frac + c.u(-0.1, 0.1), 0, 1))))
    rise = c.d(0.5, 1.0)
    lag = c.d(0.0, 0.25) if len(sides) == 2 else 0.0
    for i, s in enumerate(sides):
        tl.pose(t0 + i * lag, {k: v for k, v in poses.items() if k.startswith(s)}, rise)
    t = t0 + rise + lag
    p["hold_window"] = [round(t, 4), None]
    t = tl.hold(list(poses), t, c.d(0.8, 2.0))
    p["hold_window"][1] = round(t, 4)
    free = tuple(s for s in ("right", "left") if s not in sides)
    _fidgets(c, t0, t, free)
    return tl.pose(t, _arms_rest(*sides), c.d(0.5, 1.0))


# ---------------------------------------------------------------------------
# waves


def _wave_plan(c: _Ctx, side: str, style: str, height: str, scale: float, sign: float) -> tuple[dict, float, str]:
    """Centre and extreme poses of one waving arm; returns ``(plan, swing_deg, working_segment)``."""
    body, a = c.body, c.p["amplitude"]
    if style == "wrist":
        height = "chest"
    if style == "shoulder" and height == "chest":
        height = "shoulder"
    if style == "tired" and height == "overhead":
        height = "shoulder"
    if style in ("elbow", "tired"):
        up_hand = 0.0
        if height == "chest":  # the elbow low, the forearm up in front, the hand bent up at the wrist
            elev, plane, heading = c.u(10, 30), c.u(20, 60), c.u(-10, 20)
            up_hand = -c.u(20, 40) * _DEG
        elif height == "shoulder":
            elev, plane, heading = c.u(25, 55), c.u(40, 80), c.u(0, 40)
        else:
            elev, plane, heading = c.u(110, 145), c.u(40, 85), c.u(20, 60)
        u = direction(elev * _DEG, plane * _DEG)
        _, f0 = arm_for_height(body, side, c.wrist_height(height, 0.85 if height == "chest" else 0.5), elev * _DEG,
                               plane * _DEG, heading * _DEG)
        swing = (40.0 * a if style == "elbow" else c.u(5, 10)) * scale
        out = _OUT - np.dot(_OUT, f0) * f0
        ax = np.cross(f0, out / np.linalg.norm(out))
        fa, fb = _rot(f0, ax, sign * swing / 2 * _DEG), _rot(f0, ax, -sign * swing / 2 * _DEG)
        wf = c.u(5, 10) * scale / 2 * _DEG if style == "tired" else 0.0
        plan = {"center": _pose(c, side, u, f0, wrist_flex=up_hand),
                "a": _pose(c, side, u, fa, wrist_flex=up_hand + sign * wf),
                "b": _pose(c, side, u, fb, wrist_flex=up_hand - sign * wf)}
        return plan, swing, "forearm"
    if style == "wrist":
        elev, plane, heading = c.u(15, 35), c.u(10, 50), c.u(-20, 20)
        u = direction(elev * _DEG, plane * _DEG)
        _, f0 = arm_for_height(body, side, c.wrist_height("chest", 0.5), elev * _DEG, plane * _DEG, heading * _DEG)
        swing = (50.0 + 25.0 * c.frac) * scale
        centre = c.u(0, 10)
        palm = np.array([-0.7, 0.0, 0.7])
        wob = c.u(1, 3) * _DEG
        out = _OUT - np.dot(_OUT, f0) * f0
        ax = np.cross(f0, out / np.linalg.norm(out))
        plan = {"center": _pose(c, side, u, f0, palm, centre * _DEG),
                "a": _pose(c, side, u, _rot(f0, ax, -sign * wob), palm, (centre + sign * swing / 2) * _DEG),
                "b": _pose(c, side, u, _rot(f0, ax, sign * wob), palm, (centre - sign * swing / 2) * _DEG)}
        return plan, swing, "hand"
    # the whole arm at the shoulder, elbow nearly straight: overhead it swings side to side in
    # the frontal plane (about the forward axis), at shoulder height it sweeps about the vertical
    swing = float(np.clip(50.0 * a * scale, 5.0, 75.0)) if scale < 1 else float(np.clip(50.0 * a, 12.0, 75.0))
    if height == "shoulder":
        elev, plane, axis = c.u(80, 100), c.u(30, 70), _UP
    else:
        elev, plane, axis = min(c.u(140, 160), 178 - swing / 2), c.u(45, 90), _FWD
    flex = c.u(5, 25) * _DEG
    u0 = direction(elev * _DEG, plane * _DEG)
    bend0 = natural_bend(direction(80 * _DEG, plane * _DEG)) if elev > 100 else natural_bend(u0)
    plan, dirs = {}, {}
    for key, ang in (("center", 0.0), ("a", sign * swing / 2), ("b", -sign * swing / 2)):
        uu = _rot(u0, axis, ang * _DEG)
        plan[key] = _pose(c, side, uu, _bent(uu, flex, _rot(bend0, axis, ang * _DEG)))
        dirs[key] = uu
    swing = math.degrees(math.acos(float(np.clip(np.dot(dirs["a"], dirs["b"]), -1, 1))))
    return plan, swing, "upper_arm"


def _wave(c: _Ctx, t0: float, sides: tuple[str, ...]) -> float:
    tl, p = c.tl, c.p
    plans, swings = [], []
    for i, s in enumerate(sides):
        style = p["joint"] if i == 0 else p.get("joint2", p["joint"])
        scale = 1.0
        if len(sides) == 2:
            p.setdefault("small_side", str(c.rng.choice(("right", "left"))))
            small = p["small_side"]
            scale = p["second"] if s == small else 1.0
        sign = 1.0 if (i == 0 or p.get("phase") == "mirror") else -1.0
        plan, swing, seg = _wave_plan(c, s, style, p["height"], scale, sign)
        plans.append(plan)
        swings.append({"side": s, "style": style, "swing_deg": round(swing, 3), "segment": seg})
    p["swings"] = swings
    rise = c.d(0.5, 0.9)
    t = tl.pose(t0, {k: v for pl in plans for k, v in pl["center"].items()}, rise)
    n_half = 2 * int(p["cycles"])
    half = c.d(0.3, 0.45)
    pause_at = int(c.rng.integers(2, n_half)) if p["fidgets"] and n_half > 2 else None
    start = t
    t = _oscillate(c, t, plans, n_half, half, pause_at, c.d(0.2, 0.5))
    p["swing_window"] = [round(start, 4), round(t, 4)]
    free = tuple(s for s in ("right", "left") if s not in sides)
    _fidgets(c, t0, t, free)
    return tl.pose(t, _arms_rest(*sides), c.d(0.5, 0.9))


# ---------------------------------------------------------------------------
# hard negatives


def _guide(c: _Ctx, t0: float, side: str) -> float:
    """"This way, please": the hand carried out to the side at about chest height, palm up, held."""
    tl = c.tl
    # the upper arm out and a little forward, the forearm carried on outwards about level
    lift = 35 + 25 * c.frac
    elev = c.u(lift - 5, lift + 5) + (20 if c.p["height"] == "shoulder" else 0)
    plane, heading = c.u(50, 85), c.u(30, 70)
    u = direction(elev * _DEG, plane * _DEG)
    v = c.u(-0.15, 0.15) + (0.15 if c.p["height"] == "shoulder" else 0.0)
    f = math.sqrt(1 - v * v) * np.array([math.sin(heading * _DEG), 0.0, math.cos(heading * _DEG)]) + v * _UP
    held = _pose(c, side, u, f, palm=_UP, wrist_flex=-c.u(5, 20) * _DEG)
    t = tl.pose(t0, held, c.d(0.6, 1.1))
    t = tl.hold(list(held), t, c.d(0.8, 2.0))
    _fidgets(c, t0, t, (_other(side),))
    return tl.pose(t, _rest(side), c.d(0.6, 1.0))


def _point(c: _Ctx, t0: float, side: str) -> float:
    tl = c.tl
    elev = {"chest": c.u(55, 75), "shoulder": c.u(80, 100), "overhead": c.u(100, 115)}[c.p["height"]]
    plane = c.u(-20, 50)
    u = direction(elev * _DEG, plane * _DEG)
    flex = (25 - 20 * c.frac + c.u(-3, 3)) * _DEG
    f = _bent(u, flex)
    held = _pose(c, side, u, f, palm=np.array([-1.0, -0.3, 0.0]))
    t = tl.pose(t0, held, c.d(0.4, 0.8))
    t = tl.hold(list(held), t, c.d(0.5, 1.5))
    _fidgets(c, t0, t, (_other(side),))
    return tl.pose(t, _rest(side), c.d(0.5, 0.9))


def _beckon(c: _Ctx, t0: float, side: str) -> float:
    """"Come here": palm up, forearm forward, the hand or forearm curled towards oneself again and again."""
    tl = c.tl
    elev, plane = c.u(15, 40), c.u(0, 40)
    u = direction(elev * _DEG, plane * _DEG)
    f0 = direction(c.u(80, 105) * _DEG, c.u(0, 30) * _DEG)
    palm = np.array([0.0, 1.0, -0.3])
    side_ax = np.cross(f0, _UP)
    if c.p["joint"] == "elbow":
        curl = (12 + 16 * c.frac) * _DEG
        plan = {"center": _pose(c, side, u, f0, palm), "a": _pose(c, side, u, _rot(f0, side_ax, curl), palm),
                "b": _pose(c, side, u, f0, palm)}
    else:
        curl = (25 + 30 * c.frac) * _DEG
        plan = {"center": _pose(c, side, u, f0, palm), "a": _pose(c, side, u, f0, palm, curl),
                "b": _pose(c, side, u, f0, palm, -0.2 * curl)}
    t = tl.pose(t0, plan["center"], c.d(0.4, 0.8))
    t = _oscillate(c, t, [plan], 2 * int(c.p["cycles"]), c.d(0.2, 0.35))
    _fidgets(c, t0, t, (_other(side),))
    return tl.pose(t, _rest(side), c.d(0.4, 0.8))


def _clap(c: _Ctx, t0: float) -> float:
    tl, body = c.tl, c.body
    m = midline_out(body)
    up = c.u(-0.18, -0.05) * body.height
    fwd = c.u(0.25, 0.38) * (body.height / 1.75)
    gap = (0.06 + 0.12 * c.frac) * (body.height / 1.75)
    hand = arm_lengths(body)[2]
    plans = []
    for s in ("right", "left"):
        poses = {}
        # the elbow's carriage (its swivel about the shoulder-wrist line) is one per arm for the clap:
        # the hands open and close, the elbows do not flap independently of each other
        swivel = c.u(-5, 15) * _DEG
        for key, out in (("a", -m + gap), ("b", -m + 0.025)):
            ua, fa, flex = arm_to_point(body, s, np.array([out, up, fwd]), swivel)
            if key == "b":
                # the hands meet palm to palm: the hand (carried on along the forearm, which points in)
                # stops about a centimetre from the midline instead of passing through the other hand
                for _ in range(2):
                    out += (-m + 0.012) - (out + hand * fa[0])
                    ua, fa, flex = arm_to_point(body, s, np.array([out, up, fwd]), swivel)
            poses[key] = _pose(c, s, ua, fa, palm=np.array([-1.0, 0.0, 0.0]))
        poses["center"] = poses["a"]
        plans.append(poses)
    t = tl.pose(t0, {k: v for pl in plans for k, v in pl["center"].items()}, c.d(0.4, 0.8))
    t = _oscillate(c, t, plans, 2 * int(c.p["cycles"]), c.d(0.12, 0.25))
    _fidgets(c, t0, t, ())
    return tl.pose(t, _arms_rest("right", "left"), c.d(0.4, 0.8))


def _gait(c: _Ctx, t0: float, run: bool, backwards: bool) -> float:
    """Arms and legs of walking or running on the spot, forwards or (time-reversed) backwards."""
    tl = c.tl
    a = c.p["amplitude"]
    swing = (35.0 if run else 18.0) * a
    hip = c.u(25, 32) if run else c.u(16, 24)
    knee_swing = c.u(70, 95) if run else c.u(35, 50)
    elbow = c.u(75, 100) if run else c.u(8, 25)
    half = c.d(0.3, 0.38) if run else c.d(0.5, 0.6)
    twist = c.u(2, 6) * _DEG
    keys: list[tuple[float, dict[str, Array]]] = []
    n = 2 * int(c.p["cycles"])
    def extreme(s: float) -> dict[str, Array]:
        arms: dict[str, Array] = {}
        for side, sgn in (("right", -s), ("left", s)):
            e = sgn * swing * _DEG
            u = direction(abs(e), 0.0 if e >= 0 else math.pi)
            fl = (elbow + (10 if sgn > 0 else 0)) * _DEG
            arms.update(arm_pose(side, u, _FWD if abs(e) < 80 * _DEG else _UP, fl, math.radians(60)))
        for side, sgn in (("right", s), ("left", -s)):
            # the leg behind extends less than the one ahead flexes (gait: about 30 degrees
            # of flexion to 10-20 of extension), and stays inside the hip's extension range
            arms.update(leg_pose(side, (hip if sgn > 0 else -0.6 * hip) * _DEG, (5 if sgn > 0 else 15) * _DEG))
        arms["spine"] = R.quat(s * twist, _UP)
        return arms

    def passing(s: float) -> dict[str, Array]:
        out: dict[str, Array] = {}
        for side, sgn in (("right", s), ("left", -s)):
            out.update(leg_pose(side, 0.0, (knee_swing if sgn < 0 else 10) * _DEG))
        return out

    poses = {s: (extreme(s), passing(s)) for s in (1.0, -1.0)}  # the cycle repeats two steps
    for k in range(n):
        s = 1.0 if k % 2 == 0 else -1.0  # +1: right leg forward, left arm forward
        tk = (k + 1) * half
        keys.append((tk, poses[s][0]))
        # passing: the swing leg bent under the body, halfway to the next step
        keys.append((tk + half / 2, poses[s][1]))
    if backwards:
        end = n * half + half / 2
        keys = [(end + half - tk, q) for tk, q in reversed(keys)]
    keys.sort(key=lambda kq: kq[0])
    last: dict[str, float] = {}
    for tk, targets in keys:
        for j, q in targets.items():
            start = last.get(j, 0.0)
            tl.move(j, t0 + start, q, max(tk - start, 0.05))
            last[j] = tk
    t = max(last.values()) + t0
    c.p["swing_deg"] = round(2 * swing, 3)
    rest = {j: R.identity() for j in ("right_shoulder", "right_elbow", "right_wrist", "left_shoulder", "left_elbow",
                                      "left_wrist", "right_hip", "right_knee", "left_hip", "left_knee", "spine")}
    return tl.pose(t, rest, half * 1.5)


def _guard_pose(c: _Ctx, side: str) -> dict[str, Array]:
    elev, plane = c.u(20, 40), c.u(-25, 5)
    u = direction(elev * _DEG, plane * _DEG)
    m = midline_out(c.body)
    tgt = c.body.height * np.array([0.0, c.u(-0.01, 0.04), 0.0]) + np.array([-m + c.u(0.06, 0.12), 0.0, c.u(0.18, 0.26)])
    u, f, flex = arm_to_point(c.body, side, tgt, plane * _DEG)
    return _pose(c, side, u, f, palm=np.array([-1.0, 0.0, -0.3]))


def _boxing_guard(c: _Ctx, t0: float) -> float:
    tl = c.tl
    guard = {**_guard_pose(c, "right"), **_guard_pose(c, "left")}
    t = tl.pose(t0, guard, c.d(0.4, 0.8))
    # a boxer's bounce: the guard bobs a little, in rhythm
    bob = (2 + 4 * c.frac) * _DEG
    for _ in range(int(c.rng.integers(2, 6))):
        low = {j: R.qmul(q, R.quat(bob, np.array([1.0, 0.0, 0.0]))) for j, q in guard.items() if j.endswith("shoulder")}
        t = tl.pose(t, low, c.d(0.25, 0.4))
        t = tl.pose(t, {j: guard[j] for j in low}, c.d(0.25, 0.4))
    _fidgets(c, t0, t, ())
    return tl.pose(t, _arms_rest("right", "left"), c.d(0.4, 0.8))


def _punch(c: _Ctx, t0: float) -> float:
    tl = c.tl
    guard = {**_guard_pose(c, "right"), **_guard_pose(c, "left")}
    t = tl.pose(t0, guard, c.d(0.4, 0.7))
    side = c.p["side"]
    for k in range(int(c.p["cycles"])):
        s = side if (k % 2 == 0 or c.rng.random() < 0.4) else _other(side)
        elev = c.u(65, 80) if c.p["height"] == "chest" else c.u(82, 100)
        u = direction(elev * _DEG, c.u(-15, 5) * _DEG)
        flex = (30 - 25 * c.frac) * _DEG
        f = _bent(u, flex)
        hit = _pose(c, s, u, f, palm=np.array([0.0, -1.0, 0.0]))
        t = tl.pose(t, hit, c.d(0.12, 0.22))
        t = tl.pose(t, {j: guard[j] for j in hit}, c.d(0.2, 0.35))
    _fidgets(c, t0, t, ())
    return tl.pose(t, _arms_rest("right", "left"), c.d(0.4, 0.8))


def _slash(c: _Ctx, t0: float) -> float:
    """A diagonal strike: the arm wound up high and out, then swept fast down across the body."""
    tl, side = c.tl, c.p["side"]
    spine_s = 1.0 if side == "right" else -1.0
    t = t0
    for k in range(int(c.p["cycles"])):
        up_u = direction(c.u(125, 155) * _DEG, c.u(50, 85) * _DEG)
        high = _pose(c, side, up_u, _bent(up_u, c.u(25, 45) * _DEG))
        t = tl.pose(t, {**high, "spine": R.quat(spine_s * c.u(5, 12) * _DEG, _UP)}, c.d(0.5, 0.8))
        sweep = 60 + 40 * c.frac
        dn = direction(max(125 - sweep - c.u(0, 20), 20) * _DEG, -c.u(45, 75) * _DEG)
        low = _pose(c, side, dn, _bent(dn, c.u(5, 20) * _DEG))
        t = tl.pose(t, {**low, "spine": R.quat(-spine_s * c.u(5, 12) * _DEG, _UP)}, c.d(0.15, 0.3))
        t = tl.hold(list(low), t, c.d(0.1, 0.3))
    _fidgets(c, t0, t, (_other(side),), trunk=False)
    return tl.pose(t, {**_rest(side), "spine": R.identity()}, c.d(0.5, 0.9))


def _hand_to_head(c: _Ctx, side: str, target: Array, plane: float, palm: Array) -> dict[str, Array]:
    u, f, flex = arm_to_point(c.body, side, target, plane)
    return _pose(c, side, u, f, palm)


def _head_point(c: _Ctx, where: str) -> Array:
    """Where the wrist goes, metres from the shoulder (side coordinates)."""
    b, m = c.body, midline_out(c.body)
    head_top = float(b.rest_positions[b.index("head"), 1]) - shoulder_height(b)
    reach = sum(arm_lengths(b)[:2]) / 0.56  # forward distances in proportion to the arm (0.56 m: the default body's)
    if where == "scratch":
        return np.array([-m + c.u(0.04, 0.1), head_top - c.u(0.02, 0.08), c.u(-0.04, 0.05)])
    if where == "drink":
        return np.array([-m + c.u(0.04, 0.08), head_top * c.u(0.0, 0.15), reach * c.u(0.19, 0.23)])
    return np.array([-m + c.u(0.05, 0.1), head_top * c.u(0.1, 0.3), reach * c.u(0.17, 0.21)])  # face


def _scratch_head(c: _Ctx, t0: float) -> float:
    tl, side = c.tl, c.p["side"]
    base = _hand_to_head(c, side, _head_point(c, "scratch"), c.u(50, 85) * _DEG, np.array([-1.0, -1.0, 0.0]))
    t = tl.pose(t0, base, c.d(0.5, 0.9))
    amp = (6 + 10 * c.frac) * _DEG
    w0 = base[f"{side}_wrist"]
    plan = {"center": {f"{side}_wrist": w0}, "a": {f"{side}_wrist": R.qmul(w0, R.quat(amp, -_OUT))},
            "b": {f"{side}_wrist": R.qmul(w0, R.quat(-amp * 0.5, -_OUT))}}
    t = _oscillate(c, t, [plan], 2 * int(c.p["cycles"]), c.d(0.1, 0.18))
    _fidgets(c, t0, t, (_other(side),))
    return tl.pose(t, _rest(side), c.d(0.5, 0.9))


def _drink(c: _Ctx, t0: float) -> float:
    tl, side = c.tl, c.p["side"]
    mouth = _hand_to_head(c, side, _head_point(c, "drink"), c.u(0, 30) * _DEG, np.array([-1.0, 0.0, 0.0]))
    t = tl.pose(t0, mouth, c.d(0.6, 1.0))
    e0 = mouth[f"{side}_elbow"]
    tilt = (15 + 25 * c.frac) * _DEG  # the cup tips as the forearm turns palm up
    t = tl.move(f"{side}_elbow", t, R.qmul(e0, R.quat(tilt, np.array([0.0, -1.0 if side == "right" else 1.0, 0.0]))),
                c.d(0.4, 0.7))
    t = tl.hold(list(mouth), t, c.d(0.6, 1.8))
    t = tl.move(f"{side}_elbow", t, e0, c.d(0.3, 0.6))
    _fidgets(c, t0, t, (_other(side),))
    return tl.pose(t, _rest(side), c.d(0.6, 1.0))


def _rest_everyday(c: _Ctx, t0: float, seconds: float | None = None) -> float:
    """Standing: still with a tremor, the weight shifting, a small arm or hand adjustment."""
    tl = c.tl
    total = seconds if seconds is not None else c.u(2.0, 5.0)
    t_end = t0 + total
    joints = ["right_shoulder", "left_shoulder", "right_elbow", "left_elbow"]
    tl.hold(joints, max(t0, max(tl.free_at(j) for j in joints)), max(0.0, t_end - t0))
    n = int(c.rng.integers(0, 3)) if seconds is None else max(1, int(total / 3))
    for _ in range(n):
        _fidget(c, t0, t_end, (), trunk=True)
    return t_end


def hand_to_face(c: _Ctx, t0: float, side: str) -> float:
    """Everyday: a hand brought to the chin or cheek for a moment (no label)."""
    tl = c.tl
    face = _hand_to_head(c, side, _head_point(c, "face"), c.u(-10, 20) * _DEG, np.array([-1.0, 0.0, -1.0]))
    t = tl.pose(t0, face, c.d(0.5, 0.9))
    t = tl.hold(list(face), t, c.d(0.3, 1.2))
    return tl.pose(t, _rest(side), c.d(0.5, 0.9))


# ---------------------------------------------------------------------------
# the table


Builder = Callable[[_Ctx, float], float]

BUILDERS: dict[str, Builder] = {
    "raise_right_hand": lambda c, t: _raise(c, t, ("right",)),
    "raise_left_hand": lambda c, t: _raise(c, t, ("left",)),
    "raise_both_hands": lambda c, t: _raise(c, t, ("right", "left")),
    "wave_right_hand": lambda c, t: _wave(c, t, ("right",)),
    "wave_left_hand": lambda c, t: _wave(c, t, ("left",)),
    "wave_both_hands": lambda c, t: _wave(c, t, ("right", "left")),
    "guide_right_hand": lambda c, t: _guide(c, t, "right"),
    "guide_left_hand": lambda c, t: _guide(c, t, "left"),
    "point_right": lambda c, t: _point(c, t, "right"),
    "point_left": lambda c, t: _point(c, t, "left"),
    "beckon": lambda c, t: _beckon(c, t, c.p["side"]),
    "clap": _clap,
    "walk_arm_swing": lambda c, t: _gait(c, t, run=False, backwards=False),
    "run_arm_swing": lambda c, t: _gait(c, t, run=True, backwards=False),
    "walk_backwards": lambda c, t: _gait(c, t, run=False, backwards=True),
    "boxing_guard": _boxing_guard,
    "punch": _punch,
    "slash": _slash,
    "scratch_head": _scratch_head,
    "drink": _drink,
    "rest": lambda c, t: _rest_everyday(c, t, c.p.get("seconds")),
}
assert set(BUILDERS) == set(LABELS)


def build(label: str, tl: Timeline, t0: float, rng: np.random.Generator, params: dict) -> float:
    """Write one ``label`` gesture on ``tl`` from ``t0`` (s) with ``params`` (from :func:`draw_params`).

    ``params`` gains what the builder decided (e.g. ``swings``,
    ``swing_window``). Returns the gesture's end time, seconds.
    """
    if label not in BUILDERS:
        raise KeyError(f"unknown label {label!r}; expected one of {', '.join(LABELS)}")
    return BUILDERS[label](_Ctx(tl, rng, params), t0)


def generate(label: str, rng: np.random.Generator, body: Body | str | None = None, **params: Any) -> Generated:
    """One generated ``label`` movement, its variation drawn from ``rng`` (fixed where given).

    Parameters
    ----------
    label : str
        One of :data:`LABELS`.
    rng : numpy.random.Generator
    body : Body or str, optional
        A body or the name of one of :data:`.bodies.BODY_NAMES`; default drawn.
    **params
        Fixed variation (``speed=2.0``, ``height="chest"``, ``joint="wrist"``...).
    """
    if isinstance(body, str):
        params["body"] = body
        body = None
    p = draw_params(label, rng, **params)
    the_body = body if body is not None else body_named(p["body"])
    if body is not None:
        p["body"] = body.name
    tl = Timeline(the_body, Pose.rest(), rng, jitter=p["jitter_deg"] * _DEG)
    end = build(label, tl, 0.0, rng, p)
    p["duration"] = round(end, 4)
    return Generated(label, tl.movement(label), Pose.rest(), the_body, p)
