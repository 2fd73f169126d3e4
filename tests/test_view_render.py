"""Offscreen rendering, looked at through its pixels (needs open3d; skips without it)."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np
import pytest

from motive import axis, interp, quat, sample, simple, super_movement
from motive.view import ViewUnavailable

try:
    from motive.view._o3d import open3d

    open3d()
except ViewUnavailable as exc:  # pragma: no cover - depends on the machine
    pytest.skip(f"open3d cannot be imported: {exc}", allow_module_level=True)

from motive.view.offscreen import BACKGROUND, Renderer, save_gif
from motive.view.scene import Clip, Scene

W, H = 240, 320
BG = np.round(np.asarray(BACKGROUND) * 255).astype(int)


def raise_right_arm():
    """The right arm swings forward and up above the head (2.6 rad about -x at the shoulder)."""
    return super_movement({"right_shoulder": [(0, simple(quat(2.6, axis(-1, 0, 0)), interp([1, 0, 0]), 2.0))]}, name="raise_right")


def raise_left_arm():
    return super_movement({"left_shoulder": [(0, simple(quat(2.6, axis(-1, 0, 0)), interp([1, 0, 0]), 2.0))]}, name="raise_left")


def red(img):
    """The right side's colour (a saturated red)."""
    r, g, b = (img[..., k].astype(int) for k in range(3))
    return (r > 150) & (g < 120) & (b < 120) & (r - g > 90)


def blue(img):
    """The left side's colour (a saturated blue)."""
    r, g, b = (img[..., k].astype(int) for k in range(3))
    return (b > 140) & (r < 120) & (b - r > 60)


def foreground(img):
    return np.abs(img.astype(int) - BG).sum(-1) > 30


@pytest.fixture(scope="module")
def raised():
    tr = sample(raise_right_arm(), rate=30)
    clip = Clip.from_trajectory(tr)
    with Renderer(Scene([clip]), W, H) as r:
        frames = r.frames([0.0, clip.end])
        camera = r.camera
    return tr, frames, camera


def test_body_is_drawn(raised):
    _, (start, end), _ = raised
    assert start.shape == (H, W, 3) and start.dtype == np.uint8
    assert start.max() > 0 and start.std() > 10  # not black, not flat
    fg = foreground(start)
    assert 0.05 * fg.size < fg.sum() < 0.8 * fg.size
    assert red(start).sum() > 150 and blue(start).sum() > 150


def test_rendering_is_deterministic(raised):
    tr, (start, _), camera = raised
    with Renderer(Scene([Clip.from_trajectory(tr)]), W, H, camera) as r:
        again = r.render(0.0)
    assert np.abs(again.astype(int) - start.astype(int)).max() <= 2


def box(img, uv, half=6):
    u, v = int(round(uv[0])), int(round(uv[1]))
    return img[max(v - half, 0): v + half + 1, max(u - half, 0): u + half + 1]


def test_right_hand_region_changes_when_the_right_arm_rises(raised):
    tr, (start, end), camera = raised
    w0, w1 = camera.project(tr.position("right_wrist")[[0, -1]])
    assert np.linalg.norm(w1 - w0) > 60  # the wrist travels across the image
    # the right (red) wrist is where the camera says: at the start low, at the end high
    assert red(box(start, w0)).mean() > 0.3 and red(box(end, w1)).mean() > 0.3
    assert red(box(end, w0)).mean() < 0.05 and red(box(start, w1)).mean() < 0.05
    assert np.abs(box(start, w0).astype(int) - box(end, w0).astype(int)).mean() > 40
    assert w1[1] < w0[1] - 60  # rows grow downwards: the hand went up


def test_front_view_is_not_mirrored(raised):
    """Facing the body, its right arm (red, at -x) is on the image's left."""
    tr, (start, _), camera = raised
    cols = np.arange(W)[None, :]
    r_cols = np.broadcast_to(cols, red(start).shape)[red(start)]
    b_cols = np.broadcast_to(cols, blue(start).shape)[blue(start)]
    assert r_cols.mean() < b_cols.mean()
    right, left = camera.project(tr.positions[0, [tr.body.index("right_wrist"), tr.body.index("left_wrist")]])
    assert right[0] < left[0]


def test_left_arm_moves_the_blue_side():
    tr = sample(raise_left_arm(), rate=30)
    with Renderer(Scene([Clip.from_trajectory(tr)]), W, H) as r:
        end = r.render(tr.end)
        w1 = r.camera.project(tr.position("left_wrist")[-1])
    assert blue(box(end, w1)).mean() > 0.3


def test_gif_has_the_requested_frames(tmp_path):
    from PIL import Image

    tr = sample(raise_right_arm(), rate=30)
    with Renderer(Scene([Clip.from_trajectory(tr)]), 120, 160) as r:
        frames = r.frames(np.linspace(0, tr.end, 7))
    path = save_gif(frames, tmp_path / "raise.gif", fps=10)
    with Image.open(path) as im:
        assert im.n_frames == 7
        assert im.info["duration"] == 100 and im.info["loop"] == 0
        assert im.size == (120, 160)


def test_side_by_side_two_movements(tmp_path):
    """view_side_by_side (the matches view) draws each movement in its own place, labelled."""
    from PIL import Image

    from motive.view.window import view_side_by_side

    a, b = sample(raise_right_arm(), rate=30), sample(raise_left_arm(), rate=30)
    path = view_side_by_side([a, b], ["raise right", "raise left"], to=tmp_path / "pair.png", size=(480, 320))
    img = np.asarray(Image.open(path).convert("RGB"))
    half = img.shape[1] // 2
    # the first (right arm up) stands on the left: its raised red hand is in the left half's top;
    # the second's raised blue hand in the right half's top
    top = slice(0, img.shape[0] // 4)
    assert red(img[top, :half]).sum() > 20 and red(img[top, half:]).sum() < 5
    assert blue(img[top, half:]).sum() > 20 and blue(img[top, :half]).sum() < 5
    # labels: dark ink on the pale background over each body (nothing else up there is dark)
    ink = img[: img.shape[0] // 4].astype(int).sum(-1) < 250
    assert ink[:, :half].sum() > 100 and ink[:, half:].sum() > 100
    with pytest.raises(ValueError):
        view_side_by_side([a, b], ["one"], to=tmp_path / "x.png")


def run_cli(*args: str, env: dict | None = None, timeout: float = 120) -> subprocess.CompletedProcess:
    e = dict(os.environ)
    e.pop("DISPLAY", None)
    e.pop("WAYLAND_DISPLAY", None)
    e.update(env or {})
    return subprocess.run([sys.executable, "-m", "motive.cli", *args], capture_output=True, text=True, env=e, timeout=timeout)


def test_cli_render_png_gif_mp4_strip(tmp_path):
    from PIL import Image

    p = run_cli("render", "salute", "-o", str(tmp_path / "s.png"), "--size", "120x160", "--at", "7")
    assert p.returncode == 0, p.stderr
    assert Image.open(tmp_path / "s.png").size == (120, 160)
    p = run_cli("render", "salute", "-o", str(tmp_path / "s.gif"), "--size", "96x128", "--fps", "4")
    assert p.returncode == 0, p.stderr
    with Image.open(tmp_path / "s.gif") as im:
        assert im.n_frames == int(7 * 4) + 1  # 0 .. 7 s at 4 fps
    p = run_cli("render", "listing_3_2", "-o", str(tmp_path / "l.mp4"), "--size", "160x120", "--fps", "5")
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "l.mp4").stat().st_size > 1000
    p = run_cli("render", "salute", "-o", str(tmp_path / "strip.png"), "--size", "60x80", "--at", "0,3,7", "--json")
    assert p.returncode == 0, p.stderr
    assert Image.open(tmp_path / "strip.png").size == (3 * 60 + 2 * 4, 80)
    assert '"frames": 3' in p.stdout


def test_cli_errors_are_one_line(tmp_path):
    for args in (["render", "nope", "-o", str(tmp_path / "x.png")],
                 ["render", "salute", "-o", str(tmp_path / "x.jpg")],
                 ["render", "salute", "-o", str(tmp_path / "x.gif"), "--at", "1"],
                 ["render", "take.bvh", "-o", str(tmp_path / "x.png")]):
        p = run_cli(*args)
        assert p.returncode != 0
        lines = [l for l in p.stderr.splitlines() if l.startswith("motive:")]
        assert len(lines) == 1 and "Traceback" not in p.stderr, p.stderr


def test_view_without_a_display_suggests_render():
    t0 = time.monotonic()
    p = run_cli("view", "salute", timeout=60)
    assert p.returncode == 1
    assert "motive render" in p.stderr and "Traceback" not in p.stderr
    assert len([l for l in p.stderr.splitlines() if l.strip()]) == 1
    assert time.monotonic() - t0 < 30
    p = run_cli("view", "salute", env={"DISPLAY": ":987"}, timeout=60)  # a display nobody serves
    assert p.returncode == 1 and "motive render" in p.stderr


def test_repl_move_renders_to_a_file_without_display(tmp_path):
    out = tmp_path / "m.gif"
    code = f"m = super_movement({{'right_elbow': [(0, simple(quat(1.8, axis(-1, 0, 0)), interp([1, 0, -1]), 1.0))]}})\nmove(m)\nmove(m, to={str(out)!r}, size=(60, 80))\n"
    e = dict(os.environ)
    e.pop("DISPLAY", None)
    p = subprocess.run([sys.executable, "-m", "motive.cli", "repl"], input=code, capture_output=True, text=True, env=e, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "no display" in p.stdout and "to=" in p.stdout
    assert out.exists() and out.stat().st_size > 500
