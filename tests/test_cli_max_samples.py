"""``--max-samples`` on the commands that sample or draw: refused with the numbers, in one line, before allocating."""

from __future__ import annotations

import json
import math
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from motive import axis, linear, quat, simple, super_movement
from motive.cli import main
from motive.kinematics import SampleLimitError
from motive.mocap import movement_to_bvh, read_bvh
from motive.view.offscreen import frame_count, frame_times

REPO = Path(__file__).resolve().parent.parent
CMU = REPO.parent / "shared" / "data" / "bvh-samples" / "cmu_01_01.bvh"


def _one_line_error(capsys) -> str:
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and err.startswith("motive: ")
    return err


def _long_movement(tmp_path: Path) -> Path:
    """A library file of one 11.6-day movement (the longest a simple movement may be)."""
    f = tmp_path / "long.toml"
    f.write_text('[movement.long_raise]\nright_shoulder = [{angle = "90deg", axis = "-x", interp = "linear", duration = 1e6}]\n')
    return f


def test_render_refuses_more_samples_than_the_limit(tmp_path, capsys):
    out = tmp_path / "a.png"
    assert main(["render", "salute", "-o", str(out), "--max-samples", "10"]) == 1
    err = _one_line_error(capsys)
    assert "salute: a 7 s movement at 60 Hz" in err and "421 samples" in err and "--max-samples 10" in err
    assert not out.exists()


@pytest.mark.parametrize("ext, fps, frames", [(".gif", "1000", "7,001"), (".mp4", "200", "1,401")])
def test_render_refuses_more_animation_frames_than_the_limit(ext, fps, frames, tmp_path, capsys):
    out = tmp_path / f"a{ext}"
    assert main(["render", "salute", "-o", str(out), "--fps", fps, "--max-samples", "1000"]) == 1
    err = _one_line_error(capsys)
    assert f"--fps {fps} for 7 s" in err and f"{frames} frames" in err and "--max-samples 1,000" in err
    assert not out.exists()
    # slowed down a trillion times, the frame count would not fit in memory: refused before any is made
    assert main(["render", "salute", "-o", str(out), "--speed", "1e-12"]) == 1
    assert "more than --max-samples 250,000" in _one_line_error(capsys)


def test_render_refuses_a_strip_of_more_frames_than_the_limit(tmp_path, capsys):
    """A 1 s movement is 61 samples at 60 Hz: within --max-samples 80, its strip of 100 frames is not."""
    lib = tmp_path / "short.toml"
    lib.write_text('[movement.short]\nright_elbow = [{angle = 1, axis = "-x", interp = "linear", duration = 1}]\n')
    assert main(["render", str(lib), "-o", str(tmp_path / "s.png"), "--frames", "100", "--max-samples", "80"]) == 1
    assert "--frames 100" in _one_line_error(capsys)


def test_max_samples_must_be_a_whole_number(capsys):
    with pytest.raises(SystemExit) as ei:
        main(["render", "salute", "-o", "x.png", "--max-samples", "0"])
    assert ei.value.code == 2 and "--max-samples: must be a whole number >= 1, got '0'" in capsys.readouterr().err


@settings(max_examples=200, deadline=None)
@given(st.floats(0, 1e4), st.floats(0, 100), st.floats(0.01, 1e3))
@example(1.0, 1e-9, 1.0)  # a last frame 1e-9 s short: frame_count had added it, frame_times had not
def test_frame_count_is_the_length_of_frame_times(start, span, fps):
    assert frame_count(start, start + span, fps) == len(frame_times(start, start + span, fps))


def test_frame_count_of_an_unbounded_span():
    assert frame_count(0.0, 1e308, 1e10) == math.inf


def test_export_bvh_refuses_more_frames_than_the_limit(tmp_path, capsys):
    out = tmp_path / "x.bvh"
    assert main(["export-bvh", "salute", "-o", str(out), "--max-samples", "10"]) == 1
    err = _one_line_error(capsys)
    assert "salute: a 7 s movement at 30 Hz gives 211 frames, more than --max-samples 10" in err and "--rate" in err
    assert not out.exists()
    assert main(["export-bvh", "salute", "-o", str(out), "--rate", "1e12"]) == 1  # was a 50 TiB allocation error
    assert "7,000,000,000,001 frames" in _one_line_error(capsys)
    assert main(["export-bvh", "salute", "-o", str(out), "--max-samples", "211", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["frames"] == 211 == read_bvh(out).n_frames


def test_export_bvh_of_a_long_movement_refused_before_allocating(tmp_path, capsys):
    """An 11.6-day movement at 30 Hz is 3e7 frames: the frame times (240 MB) were made before sample() refused."""
    mv = super_movement({"right_shoulder": [(0.0, simple(quat(1.0, axis(-1, 0, 0)), linear(), 1e6))]})
    tracemalloc.start()
    try:
        with pytest.raises(SampleLimitError, match="30,000,001 samples"):
            movement_to_bvh(mv, rate=30.0)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 5_000_000, f"{peak:,} bytes traced"
    assert movement_to_bvh(mv, rate=1e-4, max_samples=101).n_frames == 101
    out = tmp_path / "long.bvh"
    assert main(["export-bvh", str(_long_movement(tmp_path)), "-o", str(out)]) == 1
    assert "long_raise: a 1e+06 s movement at 30 Hz gives 30,000,001 frames" in _one_line_error(capsys)
    assert not out.exists()


@pytest.mark.skipif(not CMU.exists(), reason="shared BVH sample not present")
def test_sample_of_a_capture_refuses_more_rows_than_the_limit(capsys):
    """``sample cmu_01_01.bvh --every 1e-9`` tried to allocate 171 GiB of row times."""
    assert main(["sample", str(CMU), "--every", "1e-9"]) == 1
    err = _one_line_error(capsys)
    assert "--every 1e-09 s gives 22,924,908,301 rows for a 22.9249 s capture" in err and "--max-samples 250,000" in err
    assert main(["sample", str(CMU), "--every", "5", "--max-samples", "6", "--json"]) == 0
    assert len(json.loads(capsys.readouterr().out)["rows"]) == 6


def test_plot_refuses_more_samples_than_the_limit(tmp_path, capsys):
    out = tmp_path / "p.png"
    assert main(["plot", "salute", "-o", str(out), "--rate", "1e6"]) == 1
    assert "7,000,001 samples, more than --max-samples 250,000; give a lower --rate" in _one_line_error(capsys)
    assert not out.exists()


def test_frames_of_a_long_render_within_the_limit_are_counted_not_made(monkeypatch, tmp_path, capsys):
    """The frame count is checked before the times are made: frame_times is never called for a refused request."""
    import motive.view.offscreen as off

    def boom(*a, **k):  # pragma: no cover - the test fails if reached
        raise AssertionError("frame times made before the count was checked")

    monkeypatch.setattr(off, "frame_times", boom)
    assert main(["render", "salute", "-o", str(tmp_path / "a.gif"), "--fps", "1e9"]) == 1
    assert "7,000,000,001 frames" in _one_line_error(capsys)


def test_classify_refuses_more_samples_than_the_limit_before_allocating(tmp_path, capsys):
    f = _long_movement(tmp_path)

    def peak(argv: list[str]) -> int:
        tracemalloc.start()
        try:
            main(argv)
            return tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()

    peak(["classify", "salute"])  # imports first
    capsys.readouterr()
    baseline = peak(["classify", "salute"])  # what any classify command takes: the shipped library read, ...
    capsys.readouterr()
    used = peak(["classify", str(f)])
    err = _one_line_error(capsys)
    assert "a 1e+06 s movement at 40 Hz gives 40,000,001 samples, more than --max-samples 250,000" in err
    assert used < baseline + 50e6  # refused before the 40 M sample times (320 MB) were made


@pytest.mark.parametrize("command", [["classify"], ["find", "salute"]])
def test_classify_and_find_take_max_samples(command, capsys):
    assert main([*command, "salute", "--max-samples", "100"]) == 1
    assert "salute: a 7 s movement at 40 Hz gives 281 samples, more than --max-samples 100" in _one_line_error(capsys)
    assert main([*command, "salute", "--json"]) == 0  # within the default limit
