"""``render`` / ``view --spans``: the class of the span covering the current time, on screen (needs open3d)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from motive.cli import main
from motive.view import ViewUnavailable
from motive.view.scene import caption_at, caption_texts

try:
    from motive.view._o3d import open3d

    open3d()
except ViewUnavailable as exc:  # pragma: no cover - depends on the machine
    pytest.skip(f"open3d cannot be imported: {exc}", allow_module_level=True)

from motive import examples
from motive.kinematics import sample
from motive.view.offscreen import Renderer
from motive.view.scene import Clip, Scene

W, H = 240, 320


def caption_pixels(img: np.ndarray, warmth: int = 8) -> np.ndarray:
    """Pixels of the light, warm caption colour (the background is cool, the floor grey, the body red/blue/beige above).

    Only the lower 30% of the image is searched, where the captions stand on
    the floor in front of the feet. ``warmth``: how much redder than blue
    (less for an MP4, whose colour is subsampled).
    """
    im = img.astype(int)
    low = np.zeros(im.shape[:2], dtype=bool)
    low[int(0.7 * im.shape[0]):] = True
    return low & (im.min(axis=-1) > 170) & (im[..., 0] - im[..., 2] >= warmth)


def test_caption_at_is_every_covering_span_in_order():
    caps = [(1.0, 2.0, "raise_hand"), (1.5, 3.0, "wave_right_hand"), (1.0, 2.0, "raise_hand"), (5.0, 6.0, "nod")]
    assert caption_at(caps, 0.5) == ""
    assert caption_at(caps, 1.0) == "raise_hand"  # a span covers its ends
    assert caption_at(caps, 1.7) == "raise_hand, wave_right_hand"  # overlapping: both, each once, by start
    assert caption_at(caps, 2.5) == "wave_right_hand"
    assert caption_at(caps, 4.0) == ""
    assert caption_at(caps, 6.0) == "nod"
    assert caption_texts(caps) == ["raise_hand", "raise_hand, wave_right_hand", "wave_right_hand", "nod"]
    assert caption_texts([]) == []


def test_a_caption_is_drawn_only_while_a_span_lasts():
    """Outside the spans the frame is pixel-identical to one whose captions are never due; inside, light letters appear."""
    tr = sample(examples.salute(), rate=30)
    clip = Clip.from_trajectory(tr, "salute")
    caps = [(1.0, 2.0, "raise_right_hand"), (4.0, 5.0, "salute")]
    times = [0.5, 1.5, 3.0, 4.5, 6.5]
    inside = [any(a <= t <= b for a, b, _ in caps) for t in times]
    scene = Scene([clip], captions=caps)
    with Renderer(scene, W, H) as r:
        frames, shown = [], []
        for t in times:
            frames.append(r.render(t))
            shown.append(scene.caption)
        camera = r.camera
    assert shown == ["", "raise_right_hand", "", "salute", ""]
    later = [(a + 100.0, b + 100.0, text) for a, b, text in caps]  # the same texts (so the same view), never shown
    with Renderer(Scene([clip], captions=later), W, H, camera) as r:
        plain = r.frames(times)
    for t, img, base, ins in zip(times, frames, plain, inside):
        differ = np.abs(img.astype(int) - base.astype(int)).max(axis=-1) > 8
        if ins:
            assert caption_pixels(img).sum() > 40, t
            assert caption_pixels(base).sum() == 0, t
            rows = np.flatnonzero(differ.any(axis=1))
            assert rows.min() >= 0.7 * H, (t, rows.min())  # the letters stand on the floor, below the body
        else:
            assert not differ.any(), t  # a caption that is not shown leaves no pixel
    # light letters on the floor: brighter than the floor around them
    img = frames[1]
    letters = caption_pixels(img)
    ys, xs = np.nonzero(letters)
    around = img[ys.min():ys.max() + 1, xs.min():xs.max() + 1].astype(int)
    floor = around[~letters[ys.min():ys.max() + 1, xs.min():xs.max() + 1]].mean(axis=0)
    assert img[letters].astype(int).mean(axis=0).mean() > floor.mean() + 50


@pytest.fixture(scope="module")
def recording_bvh(tmp_path_factory):
    """A 30 s generated recording with three gestures between rests, written as BVH (motive's own skeleton)."""
    from motive.generate import recording
    from motive.mocap.export import export_bvh

    rec = recording(0, minutes=0.5, gestures=3, distractors=(0, 1))
    return export_bvh(rec.movement, tmp_path_factory.mktemp("rec") / "rec.bvh", rec.body, rec.initial)


def run_json(capsys, *argv) -> dict:
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_render_spans_of_a_capture_writes_the_covering_class_in_each_frame(recording_bvh, tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("MOTIVE_DB", raising=False)  # the shipped classes
    found = run_json(capsys, "classify", str(recording_bvh), "--spans")["spans"]
    assert found, "the recording's gestures are found"
    caps = [(s["start"], s["end"], s["class"]) for s in found]
    gaps = [0.5 * (a["end"] + b["start"]) for a, b in zip(found, found[1:]) if b["start"] > a["end"] + 0.2]
    ends = max(s["end"] for s in found)
    times = [0.5 * (s["start"] + s["end"]) for s in found] + gaps[:2] + ([0.5 * (ends + 30.0)] if ends < 29 else [])
    out = tmp_path / "strip.png"
    info = run_json(capsys, "render", str(recording_bvh), "--spans", "-o", str(out), "--size", f"{W}x{H}",
                    "--at", ",".join(f"{t:.3f}" for t in times))
    assert info["path"] == str(out) and out.is_file() and info["frames"] == len(times)
    assert info["spans"] == found  # what find finds is what is drawn
    assert info["captions"] == [caption_at(caps, t) for t in info["times"]]
    for s, cap in zip(found, info["captions"]):
        assert s["class"] in cap.split(", ")  # a time inside a span shows its class
    assert all(c == "" for c in info["captions"][len(found):])  # between spans: nothing
    from PIL import Image

    strip = np.asarray(Image.open(out).convert("RGB"))
    for k, cap in enumerate(info["captions"]):
        frame = strip[:, k * (W + 4): k * (W + 4) + W]
        assert (caption_pixels(frame).sum() > 20) == bool(cap), (k, cap)


def test_render_spans_takes_class_names_and_library_movements(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("MOTIVE_DB", raising=False)
    every = run_json(capsys, "render", "flagging_wave", "--spans", "-o", str(tmp_path / "a.png"), "--size", f"{W}x{H}")
    classes = {s["class"] for s in every["spans"]}
    assert "wave_both_hands" in classes
    only = run_json(capsys, "render", "flagging_wave", "--spans", "wave_both_hands", "-o", str(tmp_path / "b.png"),
                    "--size", f"{W}x{H}", "--at", "4")
    assert only["spans"] and {s["class"] for s in only["spans"]} == {"wave_both_hands"}
    assert only["captions"] == ["wave_both_hands"]


def test_render_spans_of_a_toml_file_to_mp4(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("MOTIVE_DB", raising=False)
    f = tmp_path / "hello.toml"
    assert main(["show", "wave_right_hand_hello", "--kind", "movement"]) == 0
    f.write_text(capsys.readouterr().out)
    out = tmp_path / "hello.mp4"
    info = run_json(capsys, "render", str(f), "--spans", "-o", str(out), "--fps", "10", "--size", "320x240")
    assert [s["class"] for s in info["spans"]] == ["wave_right_hand"]
    assert out.is_file() and info["frames"] == len(info["times"]) and "captions" not in info
    import imageio.v3 as iio

    frames = iio.imread(out)
    assert frames.shape[0] == info["frames"] and frames.shape[1:3] == (240, 320)
    s = info["spans"][0]
    for t, f in zip(info["times"], frames):
        if s["start"] + 0.15 < t < s["end"] - 0.15:
            assert caption_pixels(f, 4).sum() > 40, t


def test_spans_errors_are_one_line(tmp_path, capsys, monkeypatch, recording_bvh):
    monkeypatch.delenv("MOTIVE_DB", raising=False)
    out = str(tmp_path / "x.png")
    for argv, words in ((["render", "salute", "--spans", "no_such_class", "-o", out], "--spans: no class 'no_such_class'"),
                        (["render", "salute", "--spans", str(recording_bvh), "-o", out], "give the movement before it"),
                        (["render", "salute", "--spans", "--matches", "-o", out], "--spans and --matches"),
                        (["view", "salute", "--spans", "--matches"], "--spans and --matches")):
        assert main(argv) == 1, argv
        err = capsys.readouterr().err
        assert words in err and err.count("\n") == 1, err
    assert not Path(out).exists()


def test_view_spans_passes_the_spans_to_the_window(tmp_path, capsys, monkeypatch):
    """Without a display to look at: the window function gets the spans' captions, and --json lists the spans."""
    import motive.view.window as window

    monkeypatch.delenv("MOTIVE_DB", raising=False)
    got = {}

    def fake_play(clip, **kw):
        got.update(kw, clip=clip)
        return window.PlayResult("time limit", 10, 1.0)

    monkeypatch.setattr(window, "display_problem", lambda: None)
    monkeypatch.setattr(window, "play", fake_play)
    info = run_json(capsys, "view", "wave_right_hand_hello", "--spans", "--time-limit", "1")
    assert [s["class"] for s in info["spans"]] == ["wave_right_hand"]
    scene = got["clip"]  # the scene built before the window opens (commands.view.view_scene), captions and all
    assert [(round(a, 3), round(b, 3), c) for a, b, c in scene.captions] == [(s["start"], s["end"], s["class"])
                                                                            for s in info["spans"]]
    monkeypatch.setattr(window, "display_problem", lambda: "no display (DISPLAY and WAYLAND_DISPLAY are not set)")
    assert main(["view", "wave_right_hand_hello", "--spans"]) == 1
    assert "motive render wave_right_hand_hello --spans -o" in capsys.readouterr().err
