"""Retargeting captures onto the default body: presets, user mappings, rest alignment, facing, units."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from test_mocap_synth import BANDAI_NAMES, MIXAMO_NAMES, capture_bvh, example_motion

from motive import rotation as R
from motive.body import Pose, default_body
from motive.mocap import (
    BVHError,
    detect_skeleton,
    load_capture,
    mapping_from_dict,
    parse_bvh,
    format_bvh,
    read_bvh,
    retarget_bvh,
    write_bvh,
)
from motive.mocap.retarget import IncompleteMappingError, required_joints, swing, wahba

MOVING = [j for j in default_body().joints if default_body().children(j)]


def _angles(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.degrees(R.angle_between(a, b))


@pytest.fixture(scope="module")
def motion():
    tr, _ = example_motion()
    root = np.tile(default_body().root_position, (len(tr.times), 1))
    root[:, 2] += np.linspace(0.0, 0.5, len(tr.times))  # walks half a metre ahead
    return tr, root


@pytest.mark.parametrize("names,preset", [(BANDAI_NAMES, "bandai"), (MIXAMO_NAMES, "mixamo")])
@pytest.mark.parametrize("yaw,z_up", [(0.0, False), (-120.0, False), (35.0, True)])
def test_foreign_axes_and_rest_pose_are_undone(motion, names, preset, yaw, z_up) -> None:
    """Limbs along local X, random twists, turned and Z-up captures, centimetres: the motion comes back exactly."""
    tr, root = motion
    b = capture_bvh(tr.orientations, root, names, yaw_deg=yaw, z_up=z_up)
    b = parse_bvh(format_bvh(b))  # through the file format
    skeleton = preset if not z_up else {**{"name": preset, "up": "z"}, "joints": names}
    r = retarget_bvh(b, skeleton)
    if not z_up:
        assert detect_skeleton(b).name == preset
    assert r.skeleton == preset
    assert abs(((r.facing_deg - yaw + 180) % 360) - 180) < 1e-6
    cols = [r.body.index(j) for j in MOVING]
    err = _angles(r.local[:, cols], tr.local[:, cols])
    assert err.max() < 1e-6, dict(zip(MOVING, err.max(axis=0)))
    _, p = r.positions()
    np.testing.assert_allclose(p, tr.positions + (root - root[:1])[:, None, :], atol=1e-7)


def test_bent_start_sets_the_shoulder_twist_from_the_elbow_plane(motion) -> None:
    """Starting with bent elbows and raised arms (not a rest pose), the alignment reads the twist off the bend."""
    start = Pose({"right_shoulder": (0.7, np.array([-1.0, 0, 0])), "right_elbow": (1.0, np.array([-1.0, 0, 0])),
                  "left_shoulder": (0.4, np.array([0, 0, 1.0])), "left_elbow": (0.8, np.array([-1.0, 0, 0])),
                  "left_hip": (0.5, np.array([-1.0, 0, 0])), "left_knee": (0.9, np.array([1.0, 0, 0]))})
    tr, _ = example_motion(initial=start)
    root = np.tile(default_body().root_position, (len(tr.times), 1))
    r = retarget_bvh(capture_bvh(tr.orientations, root, BANDAI_NAMES, yaw_deg=50, seed=3))
    for j in ("right_shoulder", "right_elbow", "left_shoulder", "left_elbow", "left_hip", "left_knee"):
        i = r.body.index(j)
        assert _angles(r.local[:, i], tr.local[:, i]).max() < 1e-6, j


def test_user_mapping_dict_toml_json(motion, tmp_path: Path) -> None:
    tr, root = motion
    names = {k: f"bone{i:02d}" for i, k in enumerate(BANDAI_NAMES)}
    b = capture_bvh(tr.orientations, root, names, along_x=False, seed=5)
    with pytest.raises(ValueError, match="cannot tell the skeleton"):
        retarget_bvh(b)
    ref = retarget_bvh(b, names)
    toml = tmp_path / "map.toml"
    toml.write_text("name = 'mine'\n[joints]\n" + "\n".join(f'{k} = "{v}"' for k, v in names.items()))
    js = tmp_path / "map.json"
    js.write_text(json.dumps(names))
    for skel in (toml, str(js)):
        r = retarget_bvh(b, skel)
        np.testing.assert_allclose(r.local, ref.local)
    assert retarget_bvh(b, toml).skeleton == "mine"
    cols = [ref.body.index(j) for j in MOVING]
    assert _angles(ref.local[:, cols], tr.local[:, cols]).max() < 1e-6
    # a partial mapping is refused unless asked for; then unmapped joints are carried by their parents
    partial = {k: v for k, v in names.items() if "left" not in k}
    with pytest.raises(IncompleteMappingError, match="left_shoulder, left_elbow, left_wrist, left_hip") as e:
        retarget_bvh(b, partial)
    assert e.value.limbs == ("left_arm", "left_leg") and "left_hand" not in e.value.missing
    r = retarget_bvh(b, partial, partial=True)
    assert r.unmapped == e.value.missing and retarget_bvh(b, names).unmapped == ()
    assert "left_elbow" not in r.fitted_joints
    assert np.allclose(np.abs(r.local[:, r.body.index("left_elbow"), 0]), 1.0)
    with pytest.raises(ValueError, match="base"):
        retarget_bvh(b, {"right_elbow": names["right_elbow"]})
    with pytest.raises(ValueError, match="mapping"):
        retarget_bvh(b, tmp_path / "missing.toml")
    with pytest.raises(ValueError):
        mapping_from_dict({"hip": 3})


def test_frame_zero_stands_facing_ahead_with_arms_down(motion) -> None:
    tr, root = motion
    r = retarget_bvh(capture_bvh(tr.orientations, root, BANDAI_NAMES, yaw_deg=-75))
    _, p = r.positions(in_place=True)
    body = r.body
    rw, lw = p[0, body.index("right_wrist")], p[0, body.index("left_wrist")]
    rs = p[0, body.index("right_shoulder")]
    assert rw[0] < 0 < lw[0]  # right is -x when facing +z
    assert rw[1] < rs[1] - 0.5  # hanging
    toe, ankle = p[0, body.index("right_toe")], p[0, body.index("right_ankle")]
    assert toe[2] > ankle[2]  # feet point ahead (+z)
    # the raise is the right arm's, forward and up
    top = p[:, body.index("right_wrist"), 1].argmax()
    assert p[top, body.index("right_wrist"), 1] > p[top, body.index("head"), 1] - 0.2
    assert p[top, body.index("right_wrist"), 0] < 0


def test_face_forward_off_keeps_the_capture_heading(motion) -> None:
    tr, root = motion
    b = capture_bvh(tr.orientations, root, BANDAI_NAMES, yaw_deg=90)
    r = retarget_bvh(b, face_forward=False)
    assert r.facing_deg == 0.0
    hip = r.local[0, 0]
    assert _angles(hip, R.quat(np.pi / 2, np.array([0.0, 1.0, 0.0]))) < 1e-6


def test_cmu_like_tpose_start(tmp_path: Path) -> None:
    """A capture that starts in a T-pose: the arms' frame-0 local rotation is the abduction about z."""
    tpose = Pose({"right_shoulder": (np.pi / 2, np.array([0, 0, -1.0])), "left_shoulder": (np.pi / 2, np.array([0, 0, 1.0]))})
    tr, _ = example_motion(initial=tpose)
    root = np.tile(default_body().root_position, (len(tr.times), 1))
    names = {"hip": "Hips", "spine": "Spine", "neck": "Neck", "head": "Head",
             **{f"{s}_{j}": f"{S}{m}" for s, S in (("right", "Right"), ("left", "Left"))
                for j, m in (("shoulder", "Arm"), ("elbow", "ForeArm"), ("wrist", "Hand"), ("hip", "UpLeg"),
                             ("knee", "Leg"), ("ankle", "Foot"), ("toe", "ToeBase"))}}
    b = capture_bvh(tr.orientations, root, names, along_x=False, unit=1 / 0.0564)
    path = write_bvh(b, tmp_path / "cmu_like.bvh")
    c = load_capture(path)
    assert c.retargeted.skeleton == "cmu"
    i = c.body.index("right_shoulder")
    assert _angles(c.trajectory.local[0, i], tpose["right_shoulder"]) < 1e-6


def test_helpers() -> None:
    rng = np.random.default_rng(1)
    a = rng.normal(size=(50, 3))
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    b = rng.normal(size=(50, 3))
    b /= np.linalg.norm(b, axis=1, keepdims=True)
    q = swing(a, b)
    np.testing.assert_allclose(R.rotate(q, a), b, atol=1e-12)
    np.testing.assert_allclose(R.rotate(swing(a, -a), a), -a, atol=1e-12)
    truth = R.exp_map(rng.normal(size=(20, 3)))
    rest = rng.normal(size=(3, 3))
    obs = R.rotate(truth[:, None, :], rest[None])
    assert _angles(wahba(rest, obs), truth).max() < 1e-6


def test_errors(tmp_path: Path) -> None:
    b = parse_bvh("HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n}\nMOTION\nFrames: 0\nFrame Time: 0.1\n")
    with pytest.raises(ValueError, match="no frames"):
        retarget_bvh(b, {"hip": "Hips"}, partial=True)
    with pytest.raises(ValueError, match="unknown skeleton"):
        retarget_bvh(b, "nonsense")
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT x\n{\nOFFSET 0 0\n")
    with pytest.raises(BVHError):
        load_capture(bad)
    assert read_bvh  # imported for the public surface


def test_required_joints_are_every_limb_but_its_tip() -> None:
    """Issue 12: "most of the body" is every joint that turns a segment of a limb."""
    from motive.body import default_body

    req = required_joints(default_body())
    assert len(req) == 15 and "hip" in req and "right_wrist" in req and "left_ankle" in req
    assert not {"head", "right_hand", "left_hand", "right_toe", "left_toe"} & set(req)


def test_mapping_with_only_the_trunk_is_refused(motion) -> None:
    """Issue 12: a bandai mapping of a CMU-named capture matched hip, spine and neck and was accepted."""
    tr, root = motion
    names = {k: (v if k in ("hip", "spine", "neck", "head") else "x" + v) for k, v in BANDAI_NAMES.items()}
    b = capture_bvh(tr.orientations, root, names, seed=2)
    with pytest.raises(IncompleteMappingError, match=r"maps only 3 of the 15 joints.*right_shoulder \(UpperArm_R\)"):
        retarget_bvh(b, "bandai")
    assert len(retarget_bvh(b, "bandai", partial=True).unmapped) == 12
