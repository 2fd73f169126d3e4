"""Messages that count things agree with the count: "joint 'x'", "joints 'x', 'y'", never "joint(s)"."""

from __future__ import annotations

import pytest

from motive.body import BodyError, default_body
from motive.generate.bodies import proportioned
from motive.notation.values import parse_path


def test_a_body_names_one_missing_joint_in_the_singular() -> None:
    with pytest.raises(BodyError, match=r"uses joint 'tail' that body") as one:
        default_body().check_joints(["tail"])
    with pytest.raises(BodyError, match=r"uses joints 'tail', 'wing' that body") as two:
        default_body().check_joints(["tail", "wing"])
    assert "(s)" not in str(one.value) + str(two.value)


def test_unknown_keys_and_parts_agree_with_their_count() -> None:
    with pytest.raises(ValueError, match=r"unknown key \['spin'\] in a cone path"):
        parse_path({"kind": "cone", "half_angle": 10, "spin": 1})
    with pytest.raises(ValueError, match=r"unknown keys \['a', 'b'\] in a cone path"):
        parse_path({"kind": "cone", "half_angle": 10, "a": 1, "b": 2})
    with pytest.raises(ValueError, match=r"unknown part \['tail'\]"):
        proportioned({"tail": 1.1}, "x")
