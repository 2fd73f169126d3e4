"""Long generated recordings with the true spans of the gestures in them.

:func:`recording` writes minutes of standing on one timeline: rests (a held
pose that trembles by the jitter), everyday movement (the weight shifting,
fidgets of an arm, a hand brought to the face, a few steps of walking on the
spot) and, between them, 10-20 labelled gestures drawn from
:data:`~.gestures.GESTURES` plus a few hard negatives
(:data:`~.gestures.HARD_NEGATIVES`) as distractors. Every item starts and
ends at rest; gestures and distractors are at least :data:`MIN_GAP` seconds
apart and everyday movements keep ``MIN_GAP / 2`` from them, so spans never
overlap. A span runs from the gesture's first
movement to the end of its return to rest, seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import rotation as R
from ..body import Body, Pose
from ..movement import SuperMovement
from .bodies import BODY_NAMES, body_named
from .gestures import GESTURES, HARD_NEGATIVES, _Ctx, build, draw_params, hand_to_face
from .timeline import Timeline

__all__ = ["TrueSpan", "Recording", "recording", "recordings", "MIN_GAP", "DISTRACTORS", "EVERYDAY"]

#: Least rest between two items, seconds.
MIN_GAP = 1.0
#: Hard negatives used as distractors (walking is everyday movement instead).
DISTRACTORS = tuple(h for h in HARD_NEGATIVES if h not in ("walk_arm_swing", "run_arm_swing", "walk_backwards"))
#: Unlabelled everyday movements placed in the rests.
EVERYDAY = ("weight_shift", "fidget", "hand_to_face", "walk")
_DEG = math.pi / 180


@dataclass(frozen=True)
class TrueSpan:
    """One item of a recording: ``label`` from ``start`` to ``end`` seconds; ``kind`` is
    ``"gesture"``, ``"distractor"`` (a hard negative, labelled with its class) or ``"everyday"``
    (``weight_shift``, ``fidget``, ``hand_to_face`` or ``walk_arm_swing``)."""

    label: str
    start: float
    end: float
    kind: str = "gesture"

    def to_dict(self) -> dict:
        return {"label": self.label, "start": round(self.start, 4), "end": round(self.end, 4), "kind": self.kind}


@dataclass(frozen=True)
class Recording:
    """A generated recording.

    Attributes
    ----------
    seed : int
    movement : SuperMovement
        Closed, ``duration`` seconds long.
    initial : Pose
    body : Body
    duration : float
        Seconds.
    items : list of TrueSpan
        Everything placed, in time order (gestures, distractors, everyday movements);
        the rest of the time is rest, the hands trembling by the jitter.
    params : list of dict
        The parameters of each gesture and distractor, in time order.
    """

    seed: int
    movement: SuperMovement
    initial: Pose
    body: Body
    duration: float
    items: list[TrueSpan] = field(default_factory=list)
    params: list[dict] = field(default_factory=list)

    @property
    def spans(self) -> list[TrueSpan]:
        """The gestures (the spans a spotter should find)."""
        return [s for s in self.items if s.kind == "gesture"]

    def trajectory(self, rate: float = 60.0):
        from ..kinematics import sample

        return sample(self.movement, self.body, rate=rate, initial=self.initial)


def _item_rng(seed: int, k: int) -> np.random.Generator:
    return np.random.default_rng([seed, 11, k])


def _gesture_params(label: str, rng: np.random.Generator, body: str) -> dict:
    p = draw_params(label, rng, body=body)
    p["speed"] = float(math.exp(rng.uniform(math.log(0.6), math.log(2.0))))
    p["fidgets"] = int(rng.integers(0, 2))
    if "cycles" in p:
        p["cycles"] = min(int(p["cycles"]), 4)
    return p


def _dry_duration(label: str, seed: int, k: int, body: Body, jitter: float) -> float:
    rng = _item_rng(seed, k)
    p = _gesture_params(label, rng, body.name)
    tl = Timeline(body, Pose.rest(), rng, jitter)
    return build(label, tl, 0.0, rng, p)


def _everyday(kind: str, tl: Timeline, t0: float, rng: np.random.Generator, room: float) -> tuple[float, str | None]:
    """Write one everyday movement from ``t0`` within ``room`` seconds; returns its end and its label (if any)."""
    p = {"speed": float(rng.uniform(0.8, 1.3)), "amplitude": float(rng.uniform(0.5, 1.2)), "fidgets": 0,
         "side": str(rng.choice(("right", "left")))}
    c = _Ctx(tl, rng, p)
    if kind == "hand_to_face":
        return hand_to_face(c, t0, p["side"]), None
    if kind == "walk":
        p["cycles"] = int(rng.integers(2, 4))
        return build("walk_arm_swing", tl, t0, rng, dict(p, label="walk_arm_swing", jitter_deg=1.0)), "walk_arm_swing"
    joint = "spine" if kind == "weight_shift" else f"{p['side']}_{rng.choice(('elbow', 'wrist', 'shoulder'))}"
    q0 = tl.orientation(joint)
    ax = rng.normal(size=3)
    if kind == "weight_shift":
        ax = np.array([0.0, 0.0, 1.0 if rng.random() < 0.5 else -1.0])
    ang = float(rng.uniform(2, 5) if kind == "weight_shift" else rng.uniform(5, 15)) * _DEG
    d = float(rng.uniform(0.5, 1.0))
    t = tl.move(joint, t0, R.qmul(q0, R.quat(ang, ax)), d)
    t = tl.hold([joint], t, min(float(rng.uniform(0.3, 1.5)), max(room - 2 * d, 0.0)))
    return tl.move(joint, t, q0, d), None


def recording(seed: int, minutes: float = 2.0, gestures: int | tuple[int, int] = (10, 20),
              distractors: tuple[int, int] = (2, 5)) -> Recording:
    """A recording of ``minutes`` with ``gestures`` labelled gestures (a number, or a range drawn from).

    Parameters
    ----------
    seed : int
        Everything is drawn from it: the body (cycling through the three
        proportions by seed), the gestures and their order, the rests and
        the everyday movements.
    minutes : float
        Length; the movement ends exactly then.
    gestures : int or (lo, hi)
        How many gestures from :data:`GESTURES` (inclusive range).
    distractors : (lo, hi)
        How many hard negatives to put among them.
    """
    rng = np.random.default_rng([seed, 11])
    body = body_named(BODY_NAMES[seed % len(BODY_NAMES)])
    n = int(gestures) if isinstance(gestures, (int, np.integer)) else int(rng.integers(gestures[0], gestures[1] + 1))
    m = int(rng.integers(distractors[0], distractors[1] + 1))
    length = float(minutes) * 60.0
    jitter = float(rng.uniform(1.0, 2.0)) * _DEG
    labels = [GESTURES[k % len(GESTURES)] for k in rng.permutation(max(n, len(GESTURES)))][:n]
    labels += [str(x) for x in rng.choice(DISTRACTORS, size=m)]
    order = list(rng.permutation(len(labels)))
    kinds = ["gesture"] * n + ["distractor"] * m
    # durations first (each item has its own rng, so the dry run and the real one agree)
    durs = [_dry_duration(labels[k], seed, k, body, jitter) for k in order]
    while m and sum(durs) + (len(order) + 1) * MIN_GAP > 0.8 * length:  # too long: fewer distractors
        drop = next(i for i in range(len(order) - 1, -1, -1) if kinds[order[i]] == "distractor")
        del order[drop], durs[drop]
        m -= 1
    busy = sum(durs) + (len(order) + 1) * MIN_GAP
    if busy > length - 1.0:
        raise ValueError(f"recording {seed}: {n} gestures need {busy:.0f} s, more than {length:.0f} s; ask for fewer or longer")
    spare = length - 1.0 - busy
    gaps = MIN_GAP + spare * rng.dirichlet(np.ones(len(order) + 1))
    tl = Timeline(body, Pose.rest(), rng, jitter)
    items: list[TrueSpan] = []
    params: list[dict] = []
    t = 0.0
    for i in range(len(order) + 1):
        gap = float(gaps[i])
        # everyday movement inside the gap, clear of its neighbours by MIN_GAP / 2 each side
        g0, g1 = t + MIN_GAP / 2, t + gap - MIN_GAP / 2
        while g1 - g0 > 3.5 and rng.random() < 0.7:
            kind = str(rng.choice(EVERYDAY, p=(0.3, 0.3, 0.2, 0.2)))
            trial = Timeline(body, Pose.rest(), np.random.default_rng([seed, 12, i]), jitter)
            need = _everyday(kind, trial, 0.0, np.random.default_rng([seed, 13, i, int(g0 * 1000)]), g1 - g0)[0]
            if need > g1 - g0 - 0.2:
                break
            end, label = _everyday(kind, tl, g0, np.random.default_rng([seed, 13, i, int(g0 * 1000)]), g1 - g0)
            items.append(TrueSpan(label or kind, g0, end, "everyday"))
            g0 = end + MIN_GAP / 2
        if g1 - g0 > 1.0:  # the rest of the rest: hands that tremble a little
            tl.hold(["right_wrist", "left_wrist"], g0, g1 - g0)
        t += gap
        if i == len(order):
            break
        k = order[i]
        krng = _item_rng(seed, k)
        p = _gesture_params(labels[k], krng, body.name)
        end = build(labels[k], tl, t, krng, p)
        p["start"], p["end"] = round(t, 4), round(end, 4)
        items.append(TrueSpan(labels[k], t, end, kinds[k]))
        params.append(p)
        t = end
    # rest until the end, the movement ending exactly at ``length``
    last = max(t, tl.end)
    tl.hold(["right_shoulder", "left_shoulder"], last, max(length - last - 0.6, 0.0))
    q = tl.orientation("spine")
    tl.move("spine", max(length - 0.6, tl.free_at("spine")), R.qmul(q, R.quat(0.5 * _DEG, np.array([0.0, 0.0, 1.0]))),
            length - max(length - 0.6, tl.free_at("spine")), jitter=0.0)
    items.sort(key=lambda s: s.start)
    return Recording(seed, tl.movement(f"recording_{seed}"), Pose.rest(), body, length, items, params)


def recordings(count: int = 20, minutes: float = 2.0, first_seed: int = 0) -> list[Recording]:
    """``count`` recordings, seeds ``first_seed ...``."""
    return [recording(s, minutes) for s in range(first_seed, first_seed + count)]
