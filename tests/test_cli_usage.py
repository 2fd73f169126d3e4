"""The ``motive`` command as a newcomer meets it: usage, global options, plain help, one spelling per option."""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import pytest

from motive.cli import build_parser, main, plain

REPO = Path(__file__).resolve().parent.parent
CMU = REPO.parent / "shared" / "data" / "bvh-samples" / "cmu_01_01.bvh"


def _parsers(parser: argparse.ArgumentParser, path=("motive",)):
    yield path, parser
    for a in parser._actions:
        if isinstance(a, argparse._SubParsersAction):
            for name, sp in a.choices.items():
                yield from _parsers(sp, (*path, name))


def test_no_command_prints_usage_and_exits_2(capsys):
    assert main([]) == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: motive") and "motive --help" in err


@pytest.mark.parametrize("command, word", [("db", "ACTION"), ("batch", "TASK")])
def test_command_without_its_action_prints_usage_and_exits_2(command, word, capsys):
    """``motive db`` alone printed the whole help on stdout and exited 0, unlike ``motive`` alone."""
    assert main([command]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.startswith(f"usage: motive {command}") and word in err
    assert err.splitlines()[-1] == f"motive {command}: name {'an action' if word == 'ACTION' else 'a task'}; " \
                                   f"'motive {command} --help' lists them"
    assert main([command, "--json"]) == 2  # an option alone names no action either


@pytest.mark.parametrize("argv", [["--json", "db", "info"], ["db", "info", "--json"], ["db", "--json", "info"]])
def test_json_before_or_after_the_subcommand(argv, tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("MOTIVE_DB", str(tmp_path / "lib.db"))
    assert main(["db", "init"]) == 0
    capsys.readouterr()
    assert main(argv) == 0
    assert json.loads(capsys.readouterr().out)["db"] == str(tmp_path / "lib.db")


def test_debug_before_the_subcommand_shows_the_traceback(capsys):
    assert main(["sample", "no_such_movement"]) == 1
    assert "no movement named 'no_such_movement'" in capsys.readouterr().err
    with pytest.raises(Exception, match="no_such_movement"):
        main(["--debug", "sample", "no_such_movement"])


def test_every_help_text_is_plain_and_described():
    for path, p in _parsers(build_parser()):
        text = p.format_help()
        for markup in ("``", ":func:", ":mod:", ":class:", ":meth:", ":data:", "`"):
            assert markup not in text, f"{' '.join(path)} --help shows {markup!r}"
        assert p.description, f"{' '.join(path)} --help has no description"


def test_one_metavar_per_option():
    # --classes names two different things: classes to list (query) and files to read classes from (classify, learn)
    exempt = {"--classes"}
    seen = defaultdict(set)
    for path, p in _parsers(build_parser()):
        for a in p._actions:
            if a.option_strings and a.nargs != 0 and not isinstance(a, argparse._SubParsersAction):
                seen[max(a.option_strings, key=len)].add(a.metavar or a.dest.upper())
    mixed = {o: sorted(m) for o, m in seen.items() if len(m) > 1 and o not in exempt}
    assert not mixed, mixed
    assert seen["--db"] == {"URL"}


def test_plain_removes_rest_markup():
    assert plain("read ``grammars/movement.cfg`` with :func:`nltk.induce_pcfg` or :meth:`~motive.store.Library.load`") == \
        "read grammars/movement.cfg with nltk.induce_pcfg or motive.store.Library.load"
    assert plain("run `motive db init` first") == "run 'motive db init' first"


def test_db_load_shipped(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("MOTIVE_DB", str(tmp_path / "lib.db"))
    assert main(["db", "load"]) == 1
    assert "--shipped" in capsys.readouterr().err
    assert main(["db", "load", "--shipped", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["added"] > 20
    assert main(["db", "load", "--shipped", "--json"]) == 0  # idempotent
    again = json.loads(capsys.readouterr().out)
    assert again["added"] == 0 and again["unchanged"] == report["added"]


def test_query_classes_says_no_none(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("MOTIVE_DB", str(tmp_path / "lib.db"))
    assert main(["db", "load", "--shipped"]) == 0
    capsys.readouterr()
    assert main(["query", "--classes"]) == 0
    out = capsys.readouterr().out
    assert "None" not in out
    assert "raise_both_hands (refines raise_right_hand, raise_left_hand):" in out
    assert "raise_right_hand_slowly (refines raise_right_hand; slowly):" in out


def test_toml_file_is_accepted_by_the_viewing_commands(tmp_path, capsys):
    f = tmp_path / "nod.toml"
    f.write_text('[movement.nod]\nneck = [{angle = "20deg", axis = "-x", interp = "ease_in_out", duration = 0.5}]\n')
    assert main(["sample", str(f), "--joint", "head", "--every", "0.5", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert [r["t"] for r in rows] == [0.0, 0.5]
    assert rows[0]["y"] == pytest.approx(1.75) and rows[1]["z"] != pytest.approx(0.0)
    several = REPO / "library" / "wave.toml"
    assert main(["sample", str(several)]) == 1
    assert "defines 6 super movements (wave_right_hand," in capsys.readouterr().err


def test_initial_pose_replaces_the_movements_own(capsys):
    assert main(["sample", "salute", "--every", "7", "--json"]) == 0
    rest = json.loads(capsys.readouterr().out)["rows"][0]
    assert main(["sample", "salute", "--every", "7", "--initial", "arms_forward", "--json"]) == 0
    forward = json.loads(capsys.readouterr().out)["rows"][0]
    assert forward["z"] > rest["z"] + 0.3  # the arm starts held forward
    assert main(["sample", "salute", "--initial", "no_pose"]) == 1
    assert "--initial no_pose: no pose of that name" in capsys.readouterr().err


def test_open_movement_message_names_what_is_open(capsys):
    assert main(["export-bvh", "salute_any", "-o", "x.bvh"]) == 1
    err = capsys.readouterr().err
    assert "'salute_any' is an open movement (right_elbow[0].angle" in err
    assert "showing" not in err


def test_render_refuses_times_outside_the_movement(tmp_path, capsys):
    for at in ("99", "-1", "0,7.5"):
        assert main(["render", "salute", "-o", str(tmp_path / "x.png"), "--at", at]) == 1
        err = capsys.readouterr().err
        assert "outside salute, which runs from 0 to 7 s" in err, err
        assert not (tmp_path / "x.png").exists()


@pytest.mark.skipif(not CMU.is_file(), reason=f"{CMU} is not here")
def test_plot_of_a_captured_clip(tmp_path, capsys):
    pytest.importorskip("matplotlib", reason="plots need matplotlib (the plot extra)")
    out = tmp_path / "cmu.png"
    assert main(["plot", str(CMU), "-o", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["movement"] == "cmu_01_01"
    assert out.stat().st_size > 10_000


def test_library_lookup_by_name(tmp_path, monkeypatch):
    from motive.store import Library

    with Library(str(tmp_path / "lib.db"), create=True) as lib:
        lib.load([REPO / "library"])
        assert lib["salute"].kind == "movement"  # movements first
        assert lib["salute", "class"].kind == "class"
        assert "salute" in lib and "raise_hand" in lib and "nothing_of_that_name" not in lib and 3 not in lib
        entries = list(lib)
        assert len(entries) == sum(lib.counts().values())
        assert {e.kind for e in entries} == {"movement", "class", "pose", "body"}
        with pytest.raises(KeyError, match="similar: salute"):
            lib["salut"]


def test_matches_still_shows_the_peak_of_a_raise_and_lower():
    from motive import axis, interp, quat, sample, simple, super_movement
    from motive.commands._matches import moved_joints, peak_time

    up_down = super_movement({"right_shoulder": [(0, simple(quat(2.5, axis(-1, 0, 0)), interp([1, 0, -1]), 1.0)),
                                                 (0.5, simple(quat(2.5, axis(1, 0, 0)), interp([1, 0, -1]), 1.0))]})
    tr = sample(up_down, rate=60)
    assert 1.0 <= peak_time(tr) <= 1.5  # held up between the two
    assert moved_joints(tr) == {"right_shoulder"}


def test_python_dash_m_motive_is_the_command(tmp_path):
    """``python -m motive`` runs the same command as the ``motive`` script, from any folder."""
    env = {k: v for k, v in os.environ.items() if k != "MOTIVE_DB"}
    env["XDG_DATA_HOME"] = str(tmp_path / "data")
    for argv, status, stream, start in ((["--help"], 0, "stdout", "usage: motive "),
                                        (["show", "no_such_movement_xyz"], 1, "stderr", "motive: ")):
        run = subprocess.run([sys.executable, "-m", "motive", *argv], cwd=tmp_path, env=env, capture_output=True,
                             text=True, timeout=120, check=False)
        assert run.returncode == status, run.stderr
        assert getattr(run, stream).strip().splitlines()[-1 if stream == "stderr" else 0].startswith(start), run.stderr
