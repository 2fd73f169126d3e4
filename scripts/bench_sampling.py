#!/usr/bin/env python3
"""Benchmark: sampling a long super movement on a 31-joint body.

Samples a 10-minute movement (every non-base joint busy with simple movements
of 0.4-3 s and pauses) at 120 Hz with ``motive.sample`` and, in the same run,
with a straightforward per-frame loop (find each joint's step, slerp between
the orientations before and after it per Eq. 2.2, compose down the tree per
Eq. 2.4/2.5). The loop runs on a subset of frames; both report joint-frames
per second, and the script prints their ratio.

    .venv/bin/python scripts/bench_sampling.py [--minutes 10] [--rate 120] [--loop-frames 2000]
"""

from __future__ import annotations

import argparse
import bisect
import time

import numpy as np

from motive import Body, SimpleMovement, Step, SuperMovement, ease, interp, linear, sample
from motive import rotation as R
from motive.paths import Cone


def body31() -> Body:
    """A 31-joint humanoid tree (the joint count of the CMU skeleton)."""
    names, parents, offsets = ["hips"], [-1], [(0, 0, 0)]

    def chain(parent: str, prefix: str, n: int, step):
        p = parent
        for i in range(n):
            names.append(f"{prefix}{i}")
            parents.append(names.index(p))
            offsets.append(step)
            p = names[-1]
        return p

    top = chain("hips", "spine_", 4, (0, 0.13, 0))
    chain(top, "head_", 2, (0, 0.12, 0))
    chain(top, "right_arm_", 6, (-0.1, -0.05, 0))
    chain(top, "left_arm_", 6, (0.1, -0.05, 0))
    chain("hips", "right_leg_", 6, (-0.03, -0.16, 0))
    chain("hips", "left_leg_", 6, (0.03, -0.16, 0))
    assert len(names) == 31, len(names)
    return Body.from_parents(names, parents, np.array(offsets, dtype=float), root_position=(0, 1.0, 0), name="body31")


def long_movement(body: Body, minutes: float, seed: int = 1, paths: bool = False) -> SuperMovement:
    """Every non-base joint busy for ``minutes``; with ``paths`` every fourth step is a cone (circumduction)."""
    rng = np.random.default_rng(seed)
    fns = [interp([10, 0, 0, -5, -5]), interp([1, 0, 0]), linear(), ease("in_out"), interp([5, 5, 5, 0, -15])]
    total = minutes * 60.0
    tracks = []
    for j in body.joints[1:]:
        steps, t = [], 0.0
        while t < total:
            d = float(rng.uniform(0.4, 3.0))
            delay = float(rng.choice([0.0, rng.uniform(0, 1.0)]))
            ax = rng.normal(size=3)
            fn = fns[int(rng.integers(len(fns)))]
            if paths and len(steps) % 4 == 3 and body.children(j):
                cone = Cone(float(rng.uniform(0.2, 0.8)), tuple(ax / np.linalg.norm(ax)), float(rng.integers(1, 3)))
                steps.append(Step(delay, SimpleMovement(None, None, fn, d, cone)))
            else:
                steps.append(Step(delay, SimpleMovement(float(rng.uniform(-1.2, 1.2)), tuple(ax / np.linalg.norm(ax)), fn, d)))
            t += delay + d
        tracks.append((j, tuple(steps)))
    return SuperMovement(tuple(tracks), name="bench")


def loop_sample(movement: SuperMovement, body: Body, times: np.ndarray) -> np.ndarray:
    """The straightforward way: one frame at a time, one joint at a time.

    Per joint the step schedule and the orientation before each step are
    prepared once; per frame and joint the current step is found by bisection
    and the orientation is the slerp (Eq. 2.2) between the orientations before
    and after it.
    """
    prepared = {}
    for joint, seq in movement.tracks:
        starts, ends, before, after, fns = [], [], [], [], []
        q, clock = R.identity(), 0.0
        for s in seq:
            start = clock + s.delay
            clock = start + s.movement.duration
            target = R.qmul(q, s.movement.rotation)
            starts.append(start); ends.append(clock); before.append(q); after.append(target)
            fns.append((s.movement.interp, s.movement.duration))
            q = target
        prepared[joint] = (starts, ends, before, after, fns)
    out = np.empty((len(times), len(body), 3))
    for k, t in enumerate(times):
        glob = [None] * len(body)
        pos = [None] * len(body)
        for i, j in enumerate(body.joints):
            q = R.identity()
            if j in prepared:
                starts, ends, before, after, fns = prepared[j]
                n = bisect.bisect_right(starts, t) - 1
                if n >= 0:
                    f, d = fns[n]
                    q = after[n] if t >= ends[n] else R.slerp(before[n], after[n], float(f((t - starts[n]) / d)))
            p = body.parents[i]
            if p < 0:
                glob[i], pos[i] = q, body.root_position
            else:
                glob[i] = R.qmul(glob[p], q)
                pos[i] = pos[p] + R.rotate(glob[p], body.offsets[i])
        out[k] = pos
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--rate", type=float, default=120.0)
    ap.add_argument("--loop-frames", type=int, default=2000, help="frames the per-frame loop samples")
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()

    body = body31()
    movement = long_movement(body, a.minutes)
    print(f"body: {len(body)} joints; movement: {movement.step_count} simple movements over {movement.end:.0f} s; rate {a.rate:g} Hz")

    best = np.inf
    for _ in range(a.repeats):
        t0 = time.perf_counter()
        tr = sample(movement, body, rate=a.rate)
        best = min(best, time.perf_counter() - t0)
    jf = len(tr.times) * len(body)
    motive_rate = jf / best

    curved = long_movement(body, a.minutes, paths=True)
    best_c = np.inf
    for _ in range(a.repeats):
        t0 = time.perf_counter()
        trc = sample(curved, body, rate=a.rate)
        best_c = min(best_c, time.perf_counter() - t0)
    curved_rate = len(trc.times) * len(body) / best_c

    rng = np.random.default_rng(0)
    sub = np.sort(rng.choice(tr.times, size=min(a.loop_frames, len(tr.times)), replace=False))
    t0 = time.perf_counter()
    ref = loop_sample(movement, body, sub)
    loop_s = time.perf_counter() - t0
    loop_rate = len(sub) * len(body) / loop_s
    idx = np.searchsorted(tr.times, sub)
    err = float(np.max(np.abs(ref - tr.positions[idx])))

    print(f"{'method':<22}{'frames':>10}{'seconds':>10}{'joint-frames/s':>18}")
    print(f"{'motive.sample':<22}{len(tr.times):>10}{best:>10.3f}{motive_rate:>18,.0f}")
    print(f"{'per-frame loop':<22}{len(sub):>10}{loop_s:>10.3f}{loop_rate:>18,.0f}")
    print(f"{'motive, 1/4 cones':<22}{len(trc.times):>10}{best_c:>10.3f}{curved_rate:>18,.0f}")
    print(f"ratio: {motive_rate / loop_rate:,.0f}x the loop; largest position difference {err:.2e} m")
    print(f"targets: >= 10,000,000 joint-frames/s ({'met' if motive_rate >= 1e7 else 'NOT met'}), >= 50x the loop ({'met' if motive_rate >= 50 * loop_rate else 'NOT met'})")


if __name__ == "__main__":
    main()
