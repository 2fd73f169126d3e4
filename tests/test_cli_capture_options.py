"""A ``.bvh`` given to the viewing commands: read strictly unless ``--lenient``, ``--partial`` and ``--skeleton``
as ``motive import`` takes them, and the reader's warnings as one ``motive: warning:`` line each."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest
from test_mocap_synth import BANDAI_NAMES, example_capture

from motive.cli import main, warn
from motive.mocap import BVHError, BVHWarning, load_capture, read_bvh, write_bvh


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    """``short``: declares 5 frames more than it holds; ``cmu_like``: only hip, spine, neck and head fit bandai."""
    d = tmp_path_factory.mktemp("captures")
    good = write_bvh(example_capture(seed=1), d / "good.bvh")
    frames = read_bvh(good).n_frames
    short = d / "short.bvh"
    short.write_text(good.read_text().replace(f"Frames: {frames}", f"Frames: {frames + 5}"))
    names = {k: (v if k in ("hip", "spine", "neck", "head") else "cmu_" + v) for k, v in BANDAI_NAMES.items()}
    cmu_like = write_bvh(example_capture(names, seed=3), d / "cmu_like.bvh")
    return {"good": good, "short": short, "cmu_like": cmu_like, "frames": frames}


def _args(command: str, f: Path, tmp_path: Path) -> list[str]:
    out = {"render": ["-o", str(tmp_path / "r.png")], "plot": ["-o", str(tmp_path / "p.png")]}
    return [command, str(f), *out.get(command, [])]


VIEWERS = ("sample", "render", "plot", "view")


@pytest.mark.parametrize("command", VIEWERS)
def test_viewing_commands_read_strictly_and_name_lenient(command, files, tmp_path, capsys):
    short = files["short"]
    assert main(_args(command, short, tmp_path)) == 1
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and err.startswith(f"motive: {short}:")
    assert "--lenient" in err and "strict=False" not in err


@pytest.mark.parametrize("command", ("sample", "view"))  # view fails later (no display) but reads first
def test_lenient_read_warns_in_one_line_not_through_python(command, files, tmp_path, capsys):
    short = files["short"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a Python warning would be an exception here
        rc = main([*_args(command, short, tmp_path), "--lenient"])
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert lines[0] == lines[0].strip() and lines[0].startswith(f"motive: warning: {short}:")
    assert f"reading the {files['frames']} complete frames" in lines[0]
    assert "BVHWarning" not in err and sum(line.startswith("motive: warning:") for line in lines) == 1
    if command == "sample":
        assert rc == 0 and len(lines) == 1 and "right_wrist position" in out


@pytest.mark.parametrize("command", VIEWERS)
def test_incomplete_mapping_names_partial_which_the_command_takes(command, files, tmp_path, capsys):
    f = files["cmu_like"]
    assert main([*_args(command, f, tmp_path), "--skeleton", "bandai"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "maps only 3 of the 15 joints" in err
    assert "--partial" in err and "partial=True" not in err
    if command == "sample":
        assert main([*_args(command, f, tmp_path), "--skeleton", "bandai", "--partial", "--json"]) == 0
        assert json.loads(capsys.readouterr().out)["rows"]


def test_plot_of_a_capture_uses_the_options(files, tmp_path, capsys):
    pytest.importorskip("matplotlib")
    out = tmp_path / "p.png"
    assert main(["plot", str(files["short"]), "-o", str(out), "--lenient"]) == 0
    err = capsys.readouterr().err
    assert err.count("motive: warning:") == 1 and "BVHWarning" not in err and out.stat().st_size > 0
    assert main(["plot", str(files["cmu_like"]), "-o", str(out), "--skeleton", "bandai", "--partial"]) == 0


def test_import_and_export_bvh_share_the_capture_options(files, tmp_path, capsys):
    """One definition of --skeleton, --lenient and --partial: the same help on every command that reads a .bvh."""
    from motive.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command").choices
    helps = {}
    for name in ("import", "export-bvh", "sample", "render", "plot", "view"):
        for a in sub[name]._actions:
            if a.dest in ("skeleton", "lenient", "partial"):
                helps.setdefault(a.dest, set()).add(a.help.split(": ", 1)[-1] if name != "import" else a.help)
    assert set(helps) == {"skeleton", "lenient", "partial"}
    assert all(len(h) == 1 for h in helps.values()), helps


def test_load_capture_keeps_its_lenient_default_and_reads_strictly_on_request(files):
    with pytest.warns(BVHWarning, match="complete frames"):
        cap = load_capture(files["short"], report=False)
    assert len(cap.trajectory.times) == files["frames"]
    with pytest.raises(BVHError, match="strict=False"):
        load_capture(files["short"], strict=True, report=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert len(load_capture(files["good"], strict=True, report=False).trajectory.times) == files["frames"]


def test_motive_warnings_reaching_the_command_line_are_one_line_each_once(capsys, monkeypatch):
    """A command that calls the library's lenient reader (load_capture) prints its warning as a line, once."""
    import argparse

    import motive.cli as cli

    def run(args: argparse.Namespace) -> int:
        warnings.warn("f.bvh:3: declares 7 frames\n   holds 5", BVHWarning, stacklevel=1)
        warnings.warn("f.bvh:3: declares 7 frames holds 5", BVHWarning, stacklevel=1)  # the same note again
        warn("f.bvh:3: declares 7 frames holds 5")
        warnings.warn("not motive's", DeprecationWarning, stacklevel=1)
        return 0

    real = cli.build_parser

    def parser() -> argparse.ArgumentParser:
        p = real()
        p.set_defaults(func=run)
        return p

    monkeypatch.setattr(cli, "build_parser", parser)
    with pytest.warns(DeprecationWarning, match="not motive's"):  # others go on to Python's machinery
        assert cli.main([]) == 0
    assert capsys.readouterr().err == "motive: warning: f.bvh:3: declares 7 frames holds 5\n"


def test_sample_of_a_capture_takes_the_nearest_frame(files, tmp_path, capsys):
    """With ``Frame Time: 0.0333333`` (as the Bandai files say), frame 15 is at 0.4999995 s: the row for 0.5 s
    showed the next frame, 0.53 s."""
    text = files["good"].read_text()
    line = next(x for x in text.splitlines() if x.startswith("Frame Time:"))
    f = tmp_path / "rounded.bvh"
    f.write_text(text.replace(line, "Frame Time: 0.0333333"))
    assert main(["sample", str(f), "--every", "0.5", "--json"]) == 0
    t = np.array([r["t"] for r in json.loads(capsys.readouterr().out)["rows"]])
    want = np.append(np.arange(0.0, t[-1] - 1e-6, 0.5), t[-1])
    assert len(t) == len(want) > 3
    np.testing.assert_allclose(t, want, atol=0.0333333 / 2)


def test_python_m_motive_cli_prints_a_warning_once(files, tmp_path):
    """``python -m motive.cli`` ran a second copy of the module: a note read twice (``render --matches``
    reads the capture again to classify it) was printed twice."""
    import os
    import subprocess
    import sys

    pytest.importorskip("open3d")
    out = tmp_path / "m.png"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(Path(__file__).resolve().parent.parent),
                                                        os.environ.get("PYTHONPATH", "")])}
    r = subprocess.run([sys.executable, "-m", "motive.cli", "render", str(files["short"]), "--lenient", "--matches",
                        "-o", str(out), "--size", "320x240"], capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("motive: warning:") == 1 and "complete frames" in r.stderr, r.stderr
