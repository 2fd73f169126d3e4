"""Classify and find on a long recording in bounded memory (issue 23).

The recogniser's arrays of samples times something large (relation margins,
joint speeds) are worked out a piece at a time; these tests check that the
pieces change nothing: a recording split into many pieces (the piece sizes
monkeypatched small) gets the same classes, probabilities and spans as with
everything in one piece.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_mocap_synth import example_capture

from motive import Trajectory, default_body, mocap, sample
from motive.cli import main
from motive.kinematics import SampleLimitError
from motive.mocap import read_bvh, write_bvh
from motive.recognition import Recogniser, criteria, features, recogniser
from motive.recognition.recogniser import RecordingLimitError, check_recording_length
from motive.recognition.classes import LIBRARY_DIR
from motive.recognition.criteria import Relation, relation_checks
from motive.recognition.features import Features

RATE = 120.0


@pytest.fixture(scope="module")
def recording() -> Trajectory:
    """Eight of the library's exemplars one after another with 1 s rests, at 120 Hz (a few thousand samples)."""
    rec = Recogniser(LIBRARY_DIR)
    body = default_body()
    parts = [sample(mv, body, times=np.arange(0.0, mv.end + 1.0, 1.0 / RATE))
             for mv, pose, _ in rec.classes.exemplars.values() if pose is None][:8]
    times, local, glob, pos, clock = [], [], [], [], 0.0
    for p in parts:
        times.append(p.times + clock)
        local.append(p.local)
        glob.append(p.orientations)
        pos.append(p.positions)
        clock += float(p.times[-1]) + 1.0 / RATE
    return Trajectory(np.concatenate(times), body.joints, np.concatenate(local), np.concatenate(glob),
                      np.concatenate(pos), body, parts[0].movement)


def _results(traj: Trajectory) -> tuple:
    rec = Recogniser(LIBRARY_DIR)   # nothing cached from another run
    c = rec.classify_trajectory(traj, explain=True, near_misses=True)
    spans = rec.find(traj)
    return c.to_dict(), [s.to_dict() for s in spans]


def test_finding_12_long_recording_in_pieces_same_classes_and_spans(recording, monkeypatch):
    T = len(recording.times)
    assert T > 2000
    monkeypatch.setattr(criteria, "_PIECE", 1 << 40)        # every relation row at once
    monkeypatch.setattr(features, "SPEED_PIECE", 1 << 40)   # every sample's joint speeds at once
    whole = _results(recording)
    assert whole[1], "the recording should hold some occurrences"
    for piece, speed_piece in ((1, 7), (3 * T + 1, 1000)):   # one row at a time / three; uneven sample pieces
        monkeypatch.setattr(criteria, "_PIECE", piece)
        monkeypatch.setattr(features, "SPEED_PIECE", speed_piece)
        assert _results(recording) == whole


def test_finding_12_relation_rows_in_pieces_equal_all_at_once(recording, monkeypatch):
    rels = [Relation("right_wrist", "right_shoulder", "y", min=-0.1, hysteresis=0.02),
            Relation("right_wrist", "right_shoulder", "-x", max=0.13, hysteresis=0.02),
            Relation("left_hand", "neck", "distance", min=0.05, max=0.3),
            Relation("right_wrist", "neck", (0.3, 0.2, 0.9), min=0.0, hysteresis=0.01),
            Relation("left_wrist", "right_wrist", "x", min=0.2, hysteresis=0.05)]
    T = len(recording.times)
    got = {}
    for piece in (1 << 40, 1, 2 * T):
        monkeypatch.setattr(criteria, "_PIECE", piece)
        f = Features.from_trajectory(recording)
        relation_checks(rels, f)
        got[piece] = [(r.evaluate(f).margin, r.evaluate(f).state) for r in rels]
    for piece in (1, 2 * T):
        for (m, s), (m0, s0) in zip(got[piece], got[1 << 40]):
            assert np.array_equal(m, m0) and np.array_equal(s, s0)


@given(st.integers(2, 300), st.integers(1, 200), st.integers(0, 2**31 - 1))
@settings(max_examples=30, deadline=None)
def test_finding_12_joint_speeds_in_pieces_equal_all_at_once(T, piece, seed):
    body = default_body()
    rng = np.random.default_rng(seed)
    times = np.cumsum(rng.uniform(0.001, 0.05, T))
    q = rng.normal(size=(T, len(body.joints), 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    glob = q.copy()
    pos = rng.normal(size=(T, len(body.joints), 3))
    traj = Trajectory(times, body.joints, q, glob, pos, body, None)
    dt = np.diff(times)
    old = features.SPEED_PIECE
    try:
        features.SPEED_PIECE = 1 << 40
        col0, S0 = Features.from_trajectory(traj)._joint_speeds(dt)
        features.SPEED_PIECE = piece
        col, S = Features.from_trajectory(traj)._joint_speeds(dt)
    finally:
        features.SPEED_PIECE = old
    assert col == col0
    assert np.array_equal(S, S0)
    assert S.shape == (T - 1, len(col0) // 2)
    assert np.all(np.isfinite(S0)) and np.all(S0 >= 0.0)


# -- the recogniser's limit on its input: MAX_RECOGNISER_SAMPLES ----------------------------------------

def test_finding_12_recogniser_limit_150000_accepted_150001_refused():
    assert recogniser.MAX_RECOGNISER_SAMPLES == 150_000
    check_recording_length(150_000, 1249.99, "LONG.bvh")          # just under: accepted
    with pytest.raises(RecordingLimitError) as exc:
        check_recording_length(150_001, 2250.0, "LONG.bvh")     # just over: refused
    msg = str(exc.value)
    assert msg.startswith("LONG.bvh: 150,001 samples (37.5 minutes), more than the recogniser's limit of 150,000")
    assert "cut it into parts" in msg and "\n" not in msg
    assert not isinstance(exc.value, SampleLimitError)   # not a --max-samples matter


def test_finding_12_long_trajectory_refused_before_features(recording, monkeypatch):
    T = len(recording.times)
    rec = Recogniser(LIBRARY_DIR)
    monkeypatch.setattr(recogniser, "MAX_RECOGNISER_SAMPLES", T)
    assert rec.find(recording, ["raise_right_hand"]) is not None        # at the limit: accepted
    monkeypatch.setattr(recogniser, "MAX_RECOGNISER_SAMPLES", T - 1)

    def no_features(*a, **k):
        raise AssertionError("features built for a refused recording")

    monkeypatch.setattr(recogniser.Features, "from_trajectory", no_features)
    for run in (lambda: rec.classify(recording), lambda: rec.find(recording), lambda: rec.classify_many([recording])):
        with pytest.raises(RecordingLimitError, match=f"{T:,} samples"):
            run()


@pytest.fixture(scope="module")
def capture(tmp_path_factory) -> tuple[Path, int]:
    d = tmp_path_factory.mktemp("long")
    f = write_bvh(example_capture(seed=1), d / "clip.bvh")
    return f, read_bvh(f).n_frames


@pytest.mark.parametrize("argv", (["classify"], ["classify", "--spans"], ["find", "raise_right_hand"]))
def test_finding_12_long_capture_refused_in_one_line_before_retargeting(argv, capture, monkeypatch, capsys):
    f, n = capture
    monkeypatch.setattr(recogniser, "MAX_RECOGNISER_SAMPLES", n)
    assert main([*argv, str(f)]) == 0                                    # at the limit: accepted
    capsys.readouterr()
    monkeypatch.setattr(recogniser, "MAX_RECOGNISER_SAMPLES", n - 1)

    def no_retarget(*a, **k):
        raise AssertionError("retargeted a refused capture")

    monkeypatch.setattr(mocap, "trajectory_from_bvh", no_retarget)
    assert main([*argv, str(f)]) == 1
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1
    assert err.startswith(f"motive: {f}: {n:,} samples (") and f"limit of {n - 1:,} samples" in err
    assert "cut it into parts" in err and "Traceback" not in err
