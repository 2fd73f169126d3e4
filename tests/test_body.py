"""Body model: well-formed limbs, bodies, poses, the default humanoid."""

import numpy as np
import pytest

from motive import Body, BodyError, Limb, Pose, Segment, default_body, quat
from motive.body import mirror_name


def test_limb_order_is_derived():
    segs = (Segment("elbow", "wrist", 0.26), Segment("shoulder", "elbow", 0.3))
    limb = Limb(segs)
    assert limb.joints == ("shoulder", "elbow", "wrist")
    assert limb.root == "shoulder" and limb.tip == "wrist"


@pytest.mark.parametrize(
    "segs, words",
    [
        ((Segment("a", "b", 1), Segment("a", "c", 1)), "'a' is heavy in 2"),
        ((Segment("a", "c", 1), Segment("b", "c", 1)), "'c' is light in 2"),
        ((Segment("a", "b", 1), Segment("b", "a", 1)), "cycle"),
        ((Segment("a", "b", 1), Segment("c", "d", 1)), "exactly one heaviest"),
    ],
)
def test_ill_formed_limbs_name_joint_and_rule(segs, words):
    with pytest.raises(BodyError, match=words):
        Limb(segs)


def test_segment_rules():
    with pytest.raises(BodyError, match="twice in one segment"):
        Segment("a", "a", 1)
    with pytest.raises(BodyError, match="length"):
        Segment("a", "b", -1)
    with pytest.raises(BodyError, match="direction"):
        Segment("a", "b", 1, (0, 0, 0))


def test_default_body_joints_and_conventions():
    b = default_body()
    for j in ["hip", "neck", "head", "right_shoulder", "right_elbow", "right_wrist", "left_shoulder", "left_elbow", "left_wrist"]:
        assert j in b
    p = dict(zip(b.joints, b.rest_positions))
    assert 1.7 < b.height < 1.8
    assert p["head"][1] == pytest.approx(1.75)
    assert min(v[1] for v in p.values()) >= -1e-9  # stands on the floor
    # right is -x, left is +x, arms hang along -y
    assert p["right_shoulder"][0] < 0 < p["left_shoulder"][0]
    for side in ("right", "left"):
        arm = p[f"{side}_wrist"] - p[f"{side}_shoulder"]
        assert arm[1] < 0 and abs(arm[0]) < 1e-12 and abs(arm[2]) < 1e-12
    # every parent precedes its children
    assert all(b.parents[i] < i for i in range(1, len(b)))


def test_body_from_parents_and_errors():
    b = Body.from_parents(["root", "a", "b", "c"], [-1, 0, 1, 1], [[0, 0, 0], [0, 1, 0], [1, 0, 0], [-1, 0, 0]])
    assert b.joints[0] == "root" and set(b.joints) == {"root", "a", "b", "c"}
    assert b.children("a") == ("b", "c")
    with pytest.raises(BodyError, match="light in two"):
        Body([Limb((Segment("r", "a", 1),)), Limb((Segment("s", "a", 1),))])
    with pytest.raises(BodyError, match="one base"):
        Body([Limb((Segment("r", "a", 1),)), Limb((Segment("s", "t", 1),))])


def test_other_bodies_and_scaling():
    b = default_body().scaled(1.5 / 1.75)
    assert b.height == pytest.approx(1.5)
    assert b.joints == default_body().joints
    assert Body.from_dict(default_body().to_dict()) == default_body()


def test_pose_values():
    p = Pose({"right_elbow": quat(1.0, [1, 0, 0])}, "bent")
    assert p == Pose({"right_elbow": (1.0, np.array([1.0, 0, 0]))}, "bent")
    assert hash(p) == hash(Pose.from_dict(p.to_dict()))
    arr = p.local_array(default_body())
    assert arr.shape == (20, 4)
    np.testing.assert_allclose(arr[default_body().index("right_elbow")], quat(1.0, [1, 0, 0]))
    with pytest.raises(BodyError, match="tail"):
        Pose({"tail": quat(1.0, [1, 0, 0])}).local_array(default_body())
    with pytest.raises(ValueError, match="unit quaternion"):
        Pose({"right_elbow": (2, 0, 0, 0)})
    assert mirror_name("right_elbow") == "left_elbow" and mirror_name("neck") == "neck"
