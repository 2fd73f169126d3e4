"""Issue 22, pictures and progress: what a new user met rendering, plotting and waiting.

Rendering tests need open3d and skip without it (as tests/test_view_render.py does).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from motive import axis, interp, quat, sample, simple, super_movement
from motive.cli import main
from motive.view import ViewUnavailable

try:
    from motive.view._o3d import open3d

    open3d()
    HAVE_O3D, WHY = True, ""
except ViewUnavailable as exc:  # pragma: no cover - depends on the machine
    HAVE_O3D, WHY = False, f"open3d cannot be imported: {exc}"

needs_o3d = pytest.mark.skipif(not HAVE_O3D, reason=WHY or "open3d renders")


def _stderr_is_a_terminal(monkeypatch) -> None:
    """Make the captured stderr say it is a terminal, as it is for a user at a shell (tqdm then draws its bar)."""
    import sys

    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)


def _json(capsys, *argv: str) -> tuple[dict, str]:
    assert main([*argv, "--json"]) == 0
    got = capsys.readouterr()
    return json.loads(got.out), got.err


# -- progress ---------------------------------------------------------------------------------------
@needs_o3d
def test_finding_render_mp4_progress(tmp_path, capsys, monkeypatch):
    """render -o x.mp4 draws a bar of its frames on a terminal's stderr, and nothing on a pipe's."""
    out = tmp_path / "s.mp4"
    info, err = _json(capsys, "render", "salute", "-o", str(out), "--size", "64x48", "--fps", "4")
    assert "render" not in err and "frame" not in err  # a pipe (or a test's capture) stays clean
    _stderr_is_a_terminal(monkeypatch)
    info, err = _json(capsys, "render", "salute", "-o", str(out), "--size", "64x48", "--fps", "4")
    n = info["frames"]
    assert n == 29
    assert "render:" in err and f"/{n} [" in err and "frame/s" in err, err  # the bar (cleared at the end, leave=False)
    assert "encode:" in err  # and a bar of the frames as the MP4 is encoded
    # a strip of stills has its bar too
    info, err = _json(capsys, "render", "salute", "--frames", "3", "-o", str(tmp_path / "s.png"), "--size", "40x48")
    assert "/3 [" in err


def test_finding_style_suite_progress(capsys):
    from motive.generate import style_suite

    items = list(style_suite(30, progress=True))
    err = capsys.readouterr().err
    assert len(items) == 30
    assert "style suite" in err and "/30 [" in err and "movement" in err, err
    list(style_suite(30))  # default: only on a terminal; the capture is not one
    assert capsys.readouterr().err == ""
    gen = style_suite(30, progress=True)  # a caller that stops early closes the bar
    next(gen)
    gen.close()
    err = capsys.readouterr().err
    assert "style suite" in err and err.endswith("\r")  # drawn, then cleared off the line


def test_finding_view_startup_progress(capsys, monkeypatch):
    """What runs before the window opens (classifying for --matches, the meshes) shows its steps."""
    pytest.importorskip("PIL")
    if not HAVE_O3D:
        pytest.skip(WHY)
    monkeypatch.delenv("MOTIVE_DB", raising=False)
    from motive.cli import build_parser
    from motive.commands._resolve import resolve_movement
    from motive.commands._spans import settle_spans
    from motive.commands.view import view_scene

    args = build_parser().parse_args(["view", "flagging_wave", "--matches", "--size", "640x480"])
    settle_spans(args)
    scene, spans = view_scene(resolve_movement(args.movement, args), args, progress=True)
    err = capsys.readouterr().err
    assert "view: classifying for --matches" in err and "view: building meshes" in err and "2/2" in err, err
    assert spans is None and len(scene.clips) > 1 and scene.meshes_built  # nothing is left to build once the window opens
    scene, _ = view_scene(resolve_movement(args.movement, args), args)  # default: quiet off a terminal
    assert capsys.readouterr().err == ""


# -- a still of a capture ------------------------------------------------------------------------------
def _raise_and_lower():
    """Rest 1 s, the right arm up over 1.5 s, held 0.5 s, down over 1.5 s, rest 1.5 s (6 s)."""
    up = simple(quat(2.4, axis(-1, 0, 0)), interp([1, 0, 0]), 1.5)
    down = simple(quat(-2.4, axis(-1, 0, 0)), interp([1, 0, 0]), 1.5)
    return super_movement({"right_shoulder": [(1.0, up), (0.5, down)], "left_wrist": [(6.0 - 1e-3, simple(
        quat(1e-3, axis(0, 0, 1)), interp([1, 0, 0]), 1e-3))]}, name="raise_and_lower")


@pytest.fixture(scope="module")
def walking_wave_bvh(tmp_path_factory):
    """The body walks 1.5 m to its left in its first 2 s, and the arm rises and falls: a capture at rest at both ends.

    (The command line plays a capture in place, dropping the walk; the still's choice ignores it either way.)
    """
    from motive.mocap import trajectory_to_bvh, write_bvh

    tr = sample(_raise_and_lower(), rate=30)
    assert tr.end >= 5.9
    root = tr.positions[:, 0] + 1.5 * np.clip(tr.times / 2.0, 0.0, 1.0)[:, None] * [1.0, 0.0, 0.0]
    path = tmp_path_factory.mktemp("cap") / "walking_wave.bvh"
    write_bvh(trajectory_to_bvh(tr.body, tr.local, 1 / 30, root), path)
    return path, tr


def test_finding_capture_still_most_movement(walking_wave_bvh, tmp_path, capsys):
    from motive.view.camera import frame_points
    from motive.view.offscreen import default_camera
    from motive.view.scene import Clip, Scene

    path, tr = walking_wave_bvh
    clip = Clip.from_trajectory(tr)
    t = clip.most_moved_time()
    assert 2.5 <= t <= 3.0, t  # the arm is up from 2.5 to 3 s (the middle of the hold), at rest at both ends
    # with the walk kept, the choice is the same (root travel and turning are taken away) ...
    walk = 1.5 * np.clip(tr.times / 2.0, 0.0, 1.0)[:, None, None] * [1.0, 0.0, 0.0]
    walking = Clip(tr.body, tr.times, tr.orientations, tr.positions + walk)
    assert walking.most_moved_time() == t
    # ... and the still's camera looks at the body where it is then: its joints' box is centred in the picture
    W, H = 240, 320
    scene = Scene([walking])
    _, at_t = walking.at(t)
    box_centre = lambda cam: (np.nanmin(cam.project(at_t), 0) + np.nanmax(cam.project(at_t), 0)) / 2  # noqa: E731
    centre = box_centre(default_camera(scene, W, H, at=t))
    assert abs(centre[0] - W / 2) < 0.05 * W and abs(centre[1] - H / 2) < 0.1 * H, centre
    every_pose = box_centre(frame_points(scene.framing_points(), W, H, floor_y=scene.floor_height()))
    assert abs(every_pose[0] - W / 2) > 0.1 * W  # what framing every pose did: the figure off to one side
    if not HAVE_O3D:
        pytest.skip(WHY)
    from PIL import Image

    info, _ = _json(capsys, "render", str(path), "-o", str(tmp_path / "still.png"), "--size", f"{W}x{H}")
    (shown,) = info["times"]
    assert 2.4 <= shown <= 3.1, shown  # not the last frame, the rest pose
    img = np.asarray(Image.open(tmp_path / "still.png").convert("RGB")).astype(int)
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    limbs = ((r > 150) & (g < 120) & (b < 120)) | ((b > 140) & (r < 120))  # the body's red and blue sides
    rows, cols = np.nonzero(limbs)
    assert limbs.sum() > 500
    # the right (red) hand is up: red pixels reach the top fifth of the picture
    assert rows.min() < H / 5
    # and the figure, 1.5 m along its walk by then, is in the middle of the picture
    centre = np.array([(cols.min() + cols.max()) / 2, (rows.min() + rows.max()) / 2])
    assert abs(centre[0] - W / 2) < 0.1 * W and abs(centre[1] - H / 2) < 0.15 * H, centre
    # a defined movement keeps its end, the pose it moves to
    info, _ = _json(capsys, "render", "salute", "-o", str(tmp_path / "salute.png"), "--size", "48x64")
    assert info["times"] == [7.0]


# -- --matches labels ------------------------------------------------------------------------------
@needs_o3d
def test_finding_matches_labels_readable(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("MOTIVE_DB", raising=False)
    from motive.cli import build_parser
    from motive.commands._matches import matches_for
    from motive.commands._resolve import resolve_movement
    from motive.view.camera import frame_points
    from motive.view.offscreen import MIN_LABEL_PIXELS, default_camera
    from motive.view.scene import Clip, Scene

    args = build_parser().parse_args(["render", "flagging_wave", "--matches", "-o", "x.png"])
    trajs, labels = matches_for(resolve_movement(args.movement, args), args.movement, args)
    assert len(labels) == 4
    unfitted = Scene([Clip.from_trajectory(t, n) for t, n in zip(trajs, labels)], labels)
    before = unfitted.label_pixels(frame_points(unfitted.framing_points(), 640, 480, floor_y=unfitted.floor_height()))
    assert before.min() < 11  # what the user met: the far labels a few pixels tall
    scene = Scene([Clip.from_trajectory(t, n) for t, n in zip(trajs, labels)], labels)
    camera = default_camera(scene, 640, 480)
    px = scene.label_pixels(camera)
    assert px.min() >= MIN_LABEL_PIXELS >= 14, px
    boxes = scene.label_boxes(camera)
    assert np.all(boxes[:, [0, 1]] >= 0) and np.all(boxes[:, 2] < 640) and np.all(boxes[:, 3] < 480)  # all in the picture
    for i in range(len(boxes)):  # no line overlaps another
        for j in range(i + 1, len(boxes)):
            a, b = boxes[i], boxes[j]
            assert a[2] <= b[0] or b[2] <= a[0] or a[3] <= b[1] or b[3] <= a[1], (scene.label_lines(), i, j)
    # each label's text survives the wrapping, in order
    assert ["".join(lines) for lines in scene.label_lines()] == [lab.replace(": ", "") for lab in labels]
    # and in the picture: dark letters, at the places the layout says
    from PIL import Image

    info, _ = _json(capsys, "render", "flagging_wave", "--matches", "-o", str(tmp_path / "m.png"), "--size", "640x480")
    img = np.asarray(Image.open(tmp_path / "m.png").convert("RGB")).astype(int)
    for left, top, right, bottom in boxes:
        cell = img[int(top):int(bottom) + 1, int(left):int(right) + 1]
        assert (cell.sum(-1) < 250).sum() > 10  # ink where each line is laid out


# -- plot ------------------------------------------------------------------------------------------
def test_finding_plot_legend_outside_and_colours_unique(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    import matplotlib.pyplot as plt
    from matplotlib.colors import to_hex

    from motive.view.plot import movement_figure

    # a capture's fit moves a dozen joints: more lines than one colour cycle of ten
    body = sample(_raise_and_lower(), rate=30).body
    tr = sample(super_movement({j: [(0.1 * k, simple(quat(0.5, axis(-1, 0, 0)), interp([1, 0, 0]), 1.0))]
                                for k, j in enumerate(body.joints[1:14])}), rate=20)
    fig = movement_figure(tr)
    try:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        for ax in fig.axes:
            legend = ax.get_legend()
            if legend is None:
                continue
            lines = [ln for ln in ax.get_lines() if not ln.get_label().startswith("_")]
            looks = [(to_hex(ln.get_color()), ln.get_linestyle()) for ln in lines]
            assert len(set(to_hex(ln.get_color()) for ln in lines)) == len(lines), looks  # every line its own colour
            box, frame = legend.get_window_extent(renderer), ax.get_window_extent(renderer)
            assert box.x0 >= frame.x1 - 1 or box.y1 <= frame.y0 + 1, (box, frame)  # beside or below the axes, not on the data
            assert box.x1 <= fig.bbox.x1 + 1  # and inside the picture
        assert len(fig.axes[0].get_lines()) == 13
    finally:
        plt.close(fig)
    assert main(["plot", "flagging_wave", "-o", str(tmp_path / "p.png")]) == 0  # and through the command
    assert (tmp_path / "p.png").stat().st_size > 10_000


# -- strips ----------------------------------------------------------------------------------------
@needs_o3d
def test_finding_strip_reports_file_size(tmp_path, capsys):
    from PIL import Image

    out = tmp_path / "strip.png"
    assert main(["render", "salute", "--frames", "4", "-o", str(out), "--size", "60x80"]) == 0
    text = capsys.readouterr().out
    w, h = Image.open(out).size
    assert (w, h) == (4 * 60 + 3 * 4, 80)
    assert f"4 frames, {w}x{h} (each frame 60x80)" in text, text
    info, _ = _json(capsys, "render", "salute", "--frames", "4", "-o", str(out), "--size", "60x80")
    assert (info["width"], info["height"], info["frame_width"], info["frame_height"]) == (w, h, 60, 80)
    info, _ = _json(capsys, "render", "salute", "-o", str(tmp_path / "one.png"), "--size", "60x80")
    assert (info["width"], info["height"]) == (60, 80)  # a still is its one frame


def test_review_held_peak_skips_frames_without_a_score():
    """A NaN score (a frame without points) is never the peak, and does not make the end pose the still."""
    import numpy as np  # noqa: PLC0415

    from motive.view.scene import held_peak  # noqa: PLC0415

    assert held_peak([0.0, 1.0, np.nan, 0.5], [0.0, 1.0, 2.0, 3.0]) == 1.0
    assert held_peak([np.nan, np.nan, np.nan], [0.0, 1.0, 2.0]) == 1.0  # nothing to go by: the middle
