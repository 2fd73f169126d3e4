"""The simulated Kinect v1 sensor of the generated suite (motive.generate.sensor, issue 20 point 6)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from motive import classify, find
from motive.generate import build_spec, suite_specs
from motive.generate.sensor import KINECT_V1_SIGMA, calibration_positions, kinect_like, sensor_trajectory


@pytest.fixture(scope="module")
def wave():
    """A generated right-hand wave and its clean 60 Hz trajectory."""
    spec = next(s for s in suite_specs(42, 0) if s.label == "wave_right_hand")
    g = build_spec(spec)
    return g, g.trajectory(60.0)


def _still(traj, seconds: float, rate: float = 60.0):
    """``seconds`` of the trajectory's first frame held still: ``(positions (T, J, 3), times (T,))``."""
    n = int(seconds * rate) + 1
    return np.repeat(traj.positions[:1], n, axis=0), np.arange(n) / rate


def _quiet(body) -> dict[str, float]:
    return {j: 0.0 for j in body.joints}


def test_finding_jitter_has_the_per_joint_sigma(wave):
    g, tr = wave
    pos, t = _still(tr, 100.0)
    f = kinect_like(pos, np.random.default_rng(1), times=t, body=g.body, bone_wobble=0.0, lost_share=0.0,
                    sigma={"right_hand": 0.05})
    sd = np.std(f.positions, axis=0).mean(axis=-1)  # (J,) per coordinate, over 3001 frames
    want = np.array([0.05 if j == "right_hand" else KINECT_V1_SIGMA[j] for j in f.joints])
    np.testing.assert_allclose(sd, want, rtol=0.05)
    # more on the hands and wrists than on the trunk, 1-3 cm
    d = dict(zip(f.joints, sd))
    assert d["left_hand"] > d["left_wrist"] > d["left_elbow"] > d["spine"]
    assert all(0.009 <= v <= 0.031 for j, v in d.items() if j != "right_hand")


def test_finding_neighbouring_points_jitter_together_as_a_tracker_s_do(wave):
    """A joint's error is its parent's plus its own part: the hand jitters against the wrist by
    sqrt(3^2 - 2.5^2) = 1.66 cm, not the 3.9 cm of independent jitter (real Kinect skeletons: 1-7 mm,
    scripts/sensor_noise.py), while each point keeps its own total."""
    g, tr = wave
    pos, t = _still(tr, 100.0)
    f = kinect_like(pos, np.random.default_rng(2), times=t, body=g.body, bone_wobble=0.0, lost_share=0.0)
    j = {n: i for i, n in enumerate(f.joints)}
    rel = np.std(f.positions[:, j["right_hand"]] - f.positions[:, j["right_wrist"]], axis=0).mean()
    assert rel == pytest.approx(math.sqrt(0.03 ** 2 - 0.025 ** 2), rel=0.06)
    rel = np.std(f.positions[:, j["left_elbow"]] - f.positions[:, j["left_shoulder"]], axis=0).mean()
    assert rel == pytest.approx(math.sqrt(0.02 ** 2 - 0.015 ** 2), rel=0.06)


@pytest.mark.parametrize("rate", [15.0, 30.0])
def test_finding_output_rate_and_lost_frames_in_short_runs(wave, rate):
    g, tr = wave
    pos, t = _still(tr, 20.0)
    f = kinect_like(pos, np.random.default_rng(2), times=t, body=g.body, rate=rate, lost_share=0.1, lost_run=(2, 5))
    n = int(round(20.0 * rate)) + 1
    assert f.positions.shape == (n, len(f.names), 3) and f.rate == rate
    np.testing.assert_allclose(np.diff(f.times), 1.0 / rate)
    assert f.lost.sum() == round(0.1 * n)
    assert not f.lost[0] and not f.lost[-1]
    np.testing.assert_array_equal(np.isnan(f.positions).any(axis=(1, 2)), f.lost)
    # runs: separated by kept frames, each 2-5 long (the last one drawn may be cut shorter to make the share)
    edges = np.diff(np.concatenate([[0], f.lost.astype(int), [0]]))
    runs = np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1)
    assert runs.max() <= 5 and (runs >= 2).sum() >= len(runs) - 1


def test_finding_bone_lengths_wobble_by_the_requested_share(wave):
    g, tr = wave
    pos, t = _still(tr, 60.0)
    f = kinect_like(pos, np.random.default_rng(3), times=t, body=g.body, sigma=_quiet(g.body), lost_share=0.0,
                    bone_wobble=0.04)
    ix = {j: i for i, j in enumerate(f.joints)}
    for child, parent in (("right_elbow", "right_shoulder"), ("left_knee", "left_hip"), ("neck", "spine")):
        length = np.linalg.norm(f.positions[:, ix[child]] - f.positions[:, ix[parent]], axis=-1)
        assert np.std(length) / np.mean(length) == pytest.approx(0.04, rel=0.1)


@pytest.mark.parametrize("pose,drop", [("t", 0.0), ("a", 45.0)])
def test_finding_untrimmed_start_and_end_hold_the_calibration_pose(wave, pose, drop):
    g, tr = wave
    kw = dict(sigma=_quiet(g.body), bone_wobble=0.0, lost_share=0.0, rate=30.0)
    clean = kinect_like(tr, np.random.default_rng(4), **kw)
    f = kinect_like(tr, np.random.default_rng(4), lead=1.5, trail=1.0, settle=0.5, pose=pose, **kw)
    assert f.lead == pytest.approx(2.0, abs=1 / 60) and f.trail == pytest.approx(1.5, abs=1 / 60)
    assert f.times[-1] == pytest.approx(clean.times[-1] + f.lead + f.trail, abs=1 / 30)
    ix = {j: i for i, j in enumerate(f.joints)}
    up = f.positions[0, ix["neck"]] - f.positions[0, ix["hip"]]
    up /= np.linalg.norm(up)
    for frames in (f.positions[f.times < 1.5], f.positions[f.times > f.times[-1] - 1.0]):
        for s in ("right", "left"):
            arm = frames[:, ix[f"{s}_hand"]] - frames[:, ix[f"{s}_shoulder"]]
            below = np.degrees(np.arcsin(-(arm @ up) / np.linalg.norm(arm, axis=-1)))
            np.testing.assert_allclose(below, drop, atol=1.0)
    # after the lead (and its settling) the movement is the clean one, shifted by the lead
    k = int(round(f.lead * 30.0))
    np.testing.assert_allclose(f.positions[k:k + len(clean.times)], clean.positions, atol=1e-9)
    with pytest.raises(ValueError, match="calibration pose 'psi'"):
        calibration_positions(tr.positions[0], g.body, "psi")


def test_finding_same_seed_same_frames(wave):
    _, tr = wave
    a, b = (kinect_like(tr, np.random.default_rng(7), lead=1.0, trail=1.0) for _ in range(2))
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.lost, b.lost)
    c = kinect_like(tr, np.random.default_rng(8), lead=1.0, trail=1.0)
    assert not np.array_equal(np.nan_to_num(a.positions), np.nan_to_num(c.positions))


def test_finding_noisy_frames_go_through_keypoint_retargeting_and_the_recogniser(wave):
    g, tr = wave
    f = kinect_like(tr, np.random.default_rng(9), rate=15.0, lost_share=0.05, lead=1.0, trail=1.0)
    kt = sensor_trajectory(f, g.body)
    assert kt.dropped_frames == int(f.lost.sum()) > 0
    assert kt.joints == g.body.joints and kt.positions.shape == (len(f.times), len(g.body.joints), 3)
    np.testing.assert_allclose(np.diff(kt.times), 1 / 15.0)
    assert np.all(np.isfinite(kt.positions))
    names = classify(kt, body=kt.body, explain=False).names
    assert isinstance(names, (list, tuple))
    for s in find(kt, body=kt.body):
        assert 0.0 <= s.start < s.end <= kt.times[-1] + 1e-9
    # with the sensor's noise off, the same path gives the clean class back
    quiet = kinect_like(tr, np.random.default_rng(9), sigma=_quiet(g.body), bone_wobble=0.0, lost_share=0.0)
    names = classify(sensor_trajectory(quiet, g.body), explain=False).names
    assert names and names[0].split(" ")[0] == "wave_right_hand"


def test_finding_evaluation_scripts_take_the_sensor_and_report_the_clean_figure(capsys, monkeypatch):
    """``evaluate_styles.py --sensor kinect --untrimmed`` and ``evaluate_spans.py --sensor kinect`` run the
    sensor path and report the clean figure of the same material next to it."""
    import json
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from _scripts import load_script

    styles = load_script("evaluate_styles", "evaluate_styles_sensor_test")
    monkeypatch.setattr(styles, "_SENSOR", None)
    styles.main(["-n", "21", "--workers", "1", "--sensor", "kinect", "--untrimmed", "--rate", "15", "--json"])
    rep = json.loads(capsys.readouterr().out)
    assert rep["sensor"]["rate"] == 15.0 and rep["sensor"]["untrimmed"] and not rep["errors"]
    assert rep["movements"] == 21 and rep["clean_accuracy"] >= 0.9
    spans = load_script("evaluate_spans", "evaluate_spans_sensor_test")
    monkeypatch.setattr(spans, "_SENSOR", None)
    spans.main(["--recordings", "1", "--minutes", "1.5", "--workers", "1", "--sensor", "kinect", "--json"])
    rep = json.loads(capsys.readouterr().out)
    assert rep["sensor"]["jitter"] == 1.0 and not rep["errors"]
    assert rep["clean"]["true"] == rep["true"] > 0 and rep["clean"]["recall"] >= 0.8
    with pytest.raises(SystemExit, match="--untrimmed needs --sensor kinect"):
        styles.main(["-n", "21", "--untrimmed"])


def test_finding_generate_imports_no_keypoint_reader_until_frames_are_retargeted():
    """motive.generate imports only the model: the sensor's way through the keypoint reader is imported on use."""
    import subprocess
    import sys

    code = ("import sys, motive.generate; "
            "bad = sorted(m for m in sys.modules if m.startswith(('motive.mocap', 'motive.recognition', 'motive.store'))); "
            "print(bad); sys.exit(1 if bad else 0)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr
