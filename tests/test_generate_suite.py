"""The style suite and the recordings: sizes, coverage, determinism, spans where the gestures move."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from motive import rotation as R
from motive.generate import (BODY_NAMES, GESTURES, HEIGHTS, LABELS, WAVE_JOINTS, build_spec, recording, style_suite,
                             suite_specs)
from motive.kinematics import schedule


def test_the_suite_covers_every_label_and_variation_with_at_least_1000_movements():
    specs = suite_specs()
    assert len(specs) >= 1000
    per = Counter(s.label for s in specs)
    assert set(per) == set(LABELS) and max(per.values()) - min(per.values()) <= 1
    assert {s.fixed["body"] for s in specs} == set(BODY_NAMES)
    assert {s.fixed["height"] for s in specs if "height" in s.fixed} == set(HEIGHTS)
    for wave in ("wave_right_hand", "wave_left_hand", "wave_both_hands"):
        assert {s.fixed["joint"] for s in specs if s.label == wave} == set(WAVE_JOINTS)
    speeds = [s.fixed["speed"] for s in specs if s.label == "raise_right_hand"]
    amps = [s.fixed["amplitude"] for s in specs]
    assert min(speeds) < 0.35 and max(speeds) > 2.6  # 0.3x to 3x, log-spaced strata
    assert min(amps) < 0.32 and max(amps) > 1.48


def test_the_suite_is_deterministic_and_items_rebuild_alone():
    a, b = suite_specs(42, seed=4), suite_specs(42, seed=4)
    assert a == b and a != suite_specs(42, seed=5)
    built = list(style_suite(42, seed=4))
    assert [g.label for g in built] == [s.label for s in a]
    again = build_spec(a[17])
    assert again.movement == built[17].movement and again.params == built[17].params


def test_a_suite_smaller_than_the_label_set_is_refused():
    with pytest.raises(ValueError, match="at least the number of labels"):
        suite_specs(5)


@pytest.fixture(scope="module")
def rec0():
    return recording(0)


def test_a_recording_has_its_length_and_its_gestures(rec0):
    assert rec0.movement.end == pytest.approx(120.0, abs=1e-9) and rec0.duration == 120.0
    assert 10 <= len(rec0.spans) <= 20 and all(s.label in GESTURES for s in rec0.spans)
    r = recording(3, minutes=2.5, gestures=12)
    assert len(r.spans) == 12 and r.movement.end == pytest.approx(150.0, abs=1e-9)
    assert r.body.name == BODY_NAMES[3 % 3]
    assert recording(3, minutes=2.5, gestures=12).movement == r.movement  # seeded


def test_a_recording_refuses_more_gestures_than_fit():
    with pytest.raises(ValueError, match="more than"):
        recording(1, minutes=0.5, gestures=20)


def test_spans_do_not_overlap_and_cover_exactly_where_the_gestures_move(rec0):
    items = rec0.items
    assert all(a.end + 0.5 <= b.start for a, b in zip(items, items[1:]))
    # every simple movement lies wholly inside one item or wholly outside all of them
    for st in schedule(rec0.movement):
        inside = [s for s in items if s.start - 1e-6 <= st.start and st.end <= s.end + 1e-6]
        straddles = [s for s in items if st.start < s.start - 1e-6 < st.end or st.start < s.end - 1e-6 < st.end]
        assert inside or not straddles, (st.joint, st.start, st.end, straddles)
    tr = rec0.trajectory(30)
    arms = [rec0.body.index(j) for j in ("right_shoulder", "right_elbow", "left_shoulder", "left_elbow")]
    for s in rec0.spans:
        m = (tr.times >= s.start) & (tr.times <= s.end)
        turned = np.degrees(R.angle_between(tr.local[m][:, arms], R.identity((int(m.sum()), len(arms)))))
        assert turned.max() > 15, s  # the arm really goes somewhere
        near = lambda t: np.degrees(R.angle_between(tr.local[np.argmin(abs(tr.times - t))][arms],  # noqa: E731
                                                     R.identity((len(arms),)))).max()
        assert near(s.start) < 8 and near(s.end) < 8, s  # and starts and ends at rest


def test_recordings_mix_gestures_with_distractors_and_everyday_movement():
    kinds = Counter()
    for seed in (0, 8):
        kinds.update(s.kind for s in recording(seed).items)
    assert kinds["gesture"] >= 20 and kinds["distractor"] >= 4 and kinds["everyday"] >= 8
