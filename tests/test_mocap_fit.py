"""Fitting rotation tracks with simple movements: error within tolerance, the knobs, rests as delays."""

from __future__ import annotations

import numpy as np
import pytest
from test_mocap_synth import BANDAI_NAMES, capture_bvh, example_motion

from motive import rotation as R
from motive.body import default_body
from motive.kinematics import sample, schedule
from motive.mocap import capture_from_bvh, fit_error, fit_tracks
from motive.movement import SimpleMovement, super_movement
from motive.timing import LINEAR, Ease, Table, interp

BODY = default_body()
MOVING = tuple(j for j in BODY.joints if BODY.children(j))


def _noisy(local: np.ndarray, deg: float, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    jitter = R.exp_map(np.radians(deg) * rng.normal(size=local.shape[:-1] + (3,)) / np.sqrt(3))
    return R.qmul(local, jitter)


@pytest.fixture(scope="module")
def motion():
    tr, m = example_motion()
    return tr, m


def test_exact_movement_comes_back_with_few_steps(motion) -> None:
    tr, m = motion
    fit = fit_tracks(tr.local, MOVING, 1 / 30, BODY, tolerance_deg=2.0)
    assert fit.report.ok and fit.report.worst_rms_deg < 2.0
    assert set(fit.movement.joints) == set(m.joints)  # joints that never move get no track
    for j, seq in m.tracks:
        assert len(fit.movement[j]) <= len(seq) + 2, (j, len(fit.movement[j]))
    # timing: the right shoulder starts after its 0.2 s rest (a delay) and the fitted rotation is the raise
    first = fit.movement["right_shoulder"][0]
    assert first.delay == pytest.approx(0.2, abs=0.05)
    assert first.movement.angle == pytest.approx(2.6, abs=0.1)
    np.testing.assert_allclose(first.movement.axis, (-1, 0, 0), atol=0.05)
    assert isinstance(first.movement.interp, (Ease, Table, type(LINEAR)))


def test_noisy_tracks_meet_the_tolerance_and_the_knob_trades_steps(motion) -> None:
    tr, _ = motion
    local = _noisy(tr.local, 1.0)
    counts = []
    for tol in (2.0, 5.0, 10.0):
        fit = fit_tracks(local, MOVING, 1 / 30, BODY, tolerance_deg=tol)
        assert fit.report.ok, str(fit.report)
        counts.append(fit.report.step_count)
    assert counts[0] >= counts[1] >= counts[2]
    capped = fit_tracks(local, MOVING, 1 / 30, BODY, tolerance_deg=1.0, max_steps=2)
    assert max(capped.report.steps) <= 2
    free = fit_tracks(local, MOVING, 1 / 30, BODY, tolerance_deg=1.0)
    longer = fit_tracks(local, MOVING, 1 / 30, BODY, tolerance_deg=1.0, min_duration=0.3)
    assert longer.report.step_count < free.report.step_count
    assert max(longer.report.steps) <= int(tr.times[-1] / 0.3)  # segments of at least 0.3 s


def test_report_is_measured_by_resampling(motion) -> None:
    tr, _ = motion
    fit = fit_tracks(_noisy(tr.local, 2.0, seed=4), MOVING, 1 / 30, BODY)
    again = fit_error(fit.movement, BODY, _noisy(tr.local, 2.0, seed=4), MOVING, 1 / 30, fit.initial)
    assert again == fit.report
    re = sample(fit.movement, BODY, times=tr.times, initial=fit.initial)
    e = np.degrees(R.angle_between(re.local, _noisy(tr.local, 2.0, seed=4)))
    cols = [BODY.index(j) for j in MOVING]
    np.testing.assert_allclose(np.sqrt((e[:, cols] ** 2).mean(axis=0)), fit.report.rms_deg, atol=1e-9)
    d = fit.report.to_dict()
    assert d["ok"] and set(d["joints"]) == set(MOVING)
    assert "tolerance 5 deg RMS: met" in str(fit.report)


def test_rests_become_delays_and_holds() -> None:
    m = super_movement({"right_elbow": [(0.5, SimpleMovement(1.0, (-1, 0, 0), interp([1, 0, -1]), 0.5)),
                                        (1.0, SimpleMovement(-0.8, (-1, 0, 0), LINEAR, 0.4))]})
    tr = sample(m, BODY, times=np.arange(0, 3.5, 1 / 60))
    fit = fit_tracks(tr.local, ["right_elbow"], 1 / 60, BODY, tolerance_deg=1.0)
    steps = fit.movement["right_elbow"]
    assert len(steps) == 2
    sched = schedule(fit.movement)
    assert sched[0].start == pytest.approx(0.5, abs=1 / 60 + 1e-9)
    assert sched[1].start == pytest.approx(2.0, abs=1 / 60 + 1e-9)
    assert steps[1].movement.duration == pytest.approx(0.4, abs=2 / 60)
    assert steps[1].movement.interp is LINEAR
    assert fit.report.max_deg[0] < 1.5


def test_long_turn_and_initial_pose() -> None:
    """More than half a turn about the vertical (a pirouette) is one movement, from a non-rest initial pose."""
    m = super_movement({"hip": [SimpleMovement(4.0, (0, 1, 0), Ease("in_out"), 2.0)]})
    start = R.quat(0.3, np.array([1.0, 0, 0]))
    init = np.tile(R.identity(), (len(BODY), 1))
    init[0] = start
    tr = sample(m, BODY, rate=60, initial=init)
    fit = fit_tracks(tr.local, ["hip"], 1 / 60, BODY, tolerance_deg=1.0)
    assert fit.report.ok
    np.testing.assert_allclose(fit.initial["hip"], start)
    total = sum(s.movement.angle for s in fit.movement["hip"])
    assert total == pytest.approx(4.0, abs=0.05)


def test_fit_is_vectorised_fast(motion) -> None:
    """About 20 joints x 12 000 frames: no Python loop per frame (generous bound for a shared machine)."""
    import time

    tr, _ = motion
    local = _noisy(np.tile(tr.local, (200, 1, 1)), 1.0)[:12000]
    t0 = time.perf_counter()
    fit_tracks(local, MOVING, 1 / 120, BODY, report=False)
    assert time.perf_counter() - t0 < 5.0


def test_capture_from_synthetic_bvh(motion) -> None:
    tr, _ = motion
    root = np.tile(BODY.root_position, (len(tr.times), 1))
    c = capture_from_bvh(capture_bvh(tr.orientations, root, BANDAI_NAMES, yaw_deg=30), tolerance_deg=3.0, name="synth")
    assert c.report.ok and c.movement.name == "synth"
    body, traj = c
    assert body is c.body and traj.positions.shape == (len(tr.times), len(BODY), 3)
    assert c.to_dict()["skeleton"] == "bandai"


def test_bad_arguments(motion) -> None:
    tr, _ = motion
    for kw in ({"tolerance_deg": 0}, {"max_steps": 0}, {"knots": 1}):
        with pytest.raises(ValueError):
            fit_tracks(tr.local, MOVING, 1 / 30, BODY, **kw)
    with pytest.raises(ValueError):
        fit_tracks(tr.local[:, :3], MOVING, 1 / 30, BODY)
    with pytest.raises(ValueError):
        fit_tracks(tr.local, MOVING, 0.0, BODY)
    one = fit_tracks(tr.local[:1], MOVING, 1 / 30, BODY)
    assert one.movement.step_count == 0 and one.report.ok
