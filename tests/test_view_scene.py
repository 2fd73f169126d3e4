"""The body meshes, clips, camera and clock: numpy only (no open3d needed)."""

from __future__ import annotations

import numpy as np
import pytest

from motive import axis, default_body, interp, quat, sample, simple, super_movement
from motive.body import Body
from motive.view.camera import Camera, frame_points
from motive.view.scene import BodyMesh, Clip, joint_sides, side_of
from motive.view.window import Clock


def raise_right_arm():
    return super_movement({"right_shoulder": [(0, simple(quat(2.6, axis(-1, 0, 0)), interp([1, 0, -1]), 2.0))]}, name="raise")


def captured_like_body() -> Body:
    """A BVH-style skeleton: CamelCase sides, zero-length segments, no default names."""
    joints = ["Hips", "Spine", "Neck", "Head", "HeadEnd", "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand",
              "RightShoulder", "RightArm", "RightForeArm", "RightHand", "LeftUpLeg", "LeftLeg", "RightUpLeg", "RightLeg"]
    parents = [-1, 0, 1, 2, 3, 2, 5, 6, 7, 2, 9, 10, 11, 0, 13, 0, 15]
    offsets = [[0, 0, 0], [0, 0.3, 0], [0, 0.25, 0], [0, 0.1, 0], [0, 0.15, 0],
               [0, 0, 0], [0.17, 0, 0], [0.28, 0, 0], [0.25, 0, 0],  # zero-length shoulder, T-pose arms
               [0, 0, 0], [-0.17, 0, 0], [-0.28, 0, 0], [-0.25, 0, 0],
               [0.1, -0.05, 0], [0, -0.45, 0], [-0.1, -0.05, 0], [0, -0.45, 0]]
    return Body.from_parents(joints, parents, offsets, root_position=(0, 1.0, 0), name="captured")


def test_sides_from_names():
    assert side_of("left_elbow") == 1 and side_of("right_wrist") == -1 and side_of("hip") == 0
    assert side_of("LeftArm") == 1 and side_of("mixamorig:RightHand") == -1
    assert side_of("LShoulder") == 1 and side_of("r_knee") == -1 and side_of("Lumbar") == 0
    sides = joint_sides(default_body())
    assert sides[default_body().index("right_hand")] == -1


def test_sides_from_positions_when_names_say_nothing():
    b = Body.from_parents(["a", "b", "c"], [-1, 0, 0], [[0, 0, 0], [0.3, 0, 0], [-0.3, 0, 0]])
    assert joint_sides(b).tolist() == [0, 1, -1]


@pytest.mark.parametrize("body", [default_body(), captured_like_body()], ids=["default", "captured"])
def test_mesh_at_rest_and_posed(body):
    mesh = BodyMesh(body)
    assert mesh.rest_local.shape == mesh.normals_local.shape == mesh.vertices.shape == mesh.colours.shape
    assert mesh.triangles.max() < len(mesh.vertices) and mesh.triangles.min() >= 0
    rest = mesh.vertices.copy()
    J = len(body)
    ident = np.tile([1.0, 0, 0, 0], (J, 1))
    mesh.pose(ident, body.rest_positions)
    np.testing.assert_allclose(mesh.vertices, rest, atol=1e-12)
    # a pose moves every vertex rigidly with its joint
    q = quat(np.linspace(0, 1, J), np.tile(axis(0.3, 1, 0.2), (J, 1)))
    pos = body.rest_positions + 0.1
    mesh.pose(q, pos)
    from motive.rotation import rotate

    want = rotate(q[mesh.owner], mesh.rest_local) + pos[mesh.owner]
    np.testing.assert_allclose(mesh.vertices, want, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-9)


def test_segments_follow_the_skeleton():
    """Every tube vertex stays within its radius of the segment between its joints, for a sampled pose."""
    body = default_body()
    tr = sample(raise_right_arm(), body, times=[2.0])
    mesh = BodyMesh(body)
    mesh.pose(tr.orientations[0], tr.positions[0])
    wrist = tr.position("right_wrist")[0]
    elbow = tr.position("right_elbow")[0]
    # vertices owned by the elbow: the forearm tube and the elbow sphere
    v = mesh.vertices[mesh.owner == body.index("right_elbow")]
    d = wrist - elbow
    u = np.clip((v - elbow) @ d / (d @ d), 0, 1)
    dist = np.linalg.norm(v - (elbow + u[:, None] * d), axis=1)
    assert dist.max() < 0.06
    assert wrist[1] > 1.6  # the arm is up


def test_zero_length_segments_get_no_tube():
    body = captured_like_body()
    mesh = BodyMesh(body)
    # nothing owned by a zero-length shoulder joint except via its arm tube (owned by the shoulder itself)
    assert np.all(np.isfinite(mesh.vertices))
    i = body.index("LeftShoulder")
    # the LeftShoulder joint coincides with Neck at rest: no sphere there, only the arm tube it turns
    owned = mesh.vertices[mesh.owner == i]
    assert len(owned) > 0 and np.ptp(owned[:, 0]) > 0.1


def test_clip_interpolates_and_holds():
    tr = sample(raise_right_arm(), rate=10)
    clip = Clip.from_trajectory(tr)
    assert clip.name == "raise"
    q, p = clip.at(-1.0)
    np.testing.assert_array_equal(p, tr.positions[0])
    q, p = clip.at(99.0)
    np.testing.assert_array_equal(p, tr.positions[-1])
    q, p = clip.at(tr.times[3])
    np.testing.assert_allclose(p, tr.positions[3])
    q, p = clip.at((tr.times[3] + tr.times[4]) / 2)
    np.testing.assert_allclose(p, (tr.positions[3] + tr.positions[4]) / 2)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0)
    with pytest.raises(ValueError):
        Clip(tr.body, tr.times, tr.orientations[:, :3], tr.positions)


def test_front_camera_is_not_mirrored():
    cam = Camera((0, 1, 5), (0, 1, 0), 640, 480)
    c = cam.project([[0, 1, 0]])[0]
    np.testing.assert_allclose(c, [319.5, 239.5])
    left, up = cam.project([[0.5, 1, 0], [0, 1.5, 0]])
    assert left[0] > 319.5  # the body's left (+x) is on the image's right
    assert up[1] < 239.5  # up is up (rows grow downwards)
    assert np.isnan(cam.project([[0, 1, 10]])).all()  # behind the camera


def test_frame_points_keeps_everything_in_view():
    tr = sample(raise_right_arm(), rate=20)
    cam = frame_points(tr.positions, 240, 320, floor_y=-0.02)
    uv = cam.project(tr.positions.reshape(-1, 3))
    assert np.all(uv[:, 0] > 0) and np.all(uv[:, 0] < 240) and np.all(uv[:, 1] > 0) and np.all(uv[:, 1] < 320)
    # and fills a good part of the image
    assert np.ptp(uv[:, 1]) > 0.6 * 320


def test_clock_pause_step_restart_speed_loop():
    now = [0.0]
    c = Clock(0.0, 2.0, speed=1.0, loop=True, now=lambda: now[0])
    now[0] = 1.0
    assert c.time() == pytest.approx(1.0)
    c.toggle()
    now[0] = 5.0
    assert c.time() == pytest.approx(1.0)  # paused
    c.step(3)
    assert c.time() == pytest.approx(1.1)
    c.step(-60)
    assert c.time() == 0.0
    c.toggle()
    c.scale_speed(2.0)
    now[0] = 5.5
    assert c.time() == pytest.approx(1.0)
    now[0] = 6.0 + 0.6 * 2 / 2 + 0.0  # past the end + hold: loops
    assert c.time() <= 2.0
    c.restart()
    assert c.time() == 0.0
    once = Clock(0.0, 1.0, loop=False, now=lambda: now[0])
    now[0] += 10
    assert once.time() == 1.0 and once.finished
