"""One motion, one answer (issue 21, point 3).

A movement classified by name, its sampled trajectory (no movement attached:
what a capture is) and its own BVH export go through the same rules, so they
are given the same classes; and so is a captured clip, stored in a library
with ``motive import --store``, classified by its stored name, from its own
``export-bvh`` output and from the original file.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
from dataclasses import replace
from pathlib import Path

import pytest

from motive.recognition import default_recogniser

BANDAI = Path(os.environ.get("MOTIVE_SHARED_DATA", Path(__file__).resolve().parents[2] / "shared" / "data")) / "bandai-dev"


@pytest.fixture(scope="module")
def rec():
    return default_recogniser()


def _reported(r) -> list[str]:
    """The classes a result reports on their own (not within another's), in rank order."""
    return [m.name for m in r.matches if m.within is None]


def test_a_movement_its_sampling_and_its_bvh_export_give_the_same_classes(rec, tmp_path, monkeypatch):
    from motive.commands._resolve import resolve_movement
    from motive.mocap import export_bvh, load_trajectory
    from motive.notation import read_paths
    from motive.resources import LIBRARY_DIR

    monkeypatch.delenv("MOTIVE_DB", raising=False)
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "no-user-library"))
    names = [e.name for e in read_paths([LIBRARY_DIR]).movements if not e.is_open and not e.is_simple]
    assert len(names) >= 30
    for name in names:
        got = resolve_movement(name, argparse.Namespace(db=None, initial=None))
        by_name = rec.classify(got.movement, got.initial, got.body, explain=False)
        traj = rec.trajectory(got.movement, got.initial, got.body)
        sampled = rec.classify(replace(traj, movement=None), explain=False)
        path = export_bvh(got.movement, tmp_path / f"{name}.bvh", got.body, got.initial, rate=120.0)
        exported = rec.classify(load_trajectory(str(path)), explain=False)
        # the sampling is the same samples: the same events and every class, within others' or not
        assert [m.name for m in sampled.matches] == [m.name for m in by_name.matches], name
        assert sampled.events == by_name.events, name
        # the export samples at 120 Hz instead of at the movement's own steps: the same reported classes
        assert _reported(exported) == _reported(by_name), (name, exported.matches, by_name.matches)


@pytest.mark.skipif(not (BANDAI / "dataset-2_wave-right-hand_normal_001.bvh").is_file(),
                    reason="the bandai-dev clips are not here (../shared/data/bandai-dev)")
def test_a_stored_capture_by_name_its_export_and_its_file_give_the_same_classes(tmp_path, monkeypatch):
    from motive.cli import main

    clip = BANDAI / "dataset-2_wave-right-hand_normal_001.bvh"
    monkeypatch.setenv("MOTIVE_DB", f"sqlite:///{tmp_path / 'lib.db'}")
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "xdg"))
    assert main(["db", "load", "--shipped"]) == 0
    assert main(["import", str(clip), "--store"]) == 0
    name = clip.stem
    out = tmp_path / "again.bvh"
    assert main(["export-bvh", name, "-o", str(out)]) == 0

    answers = {}
    for what in (name, str(out), str(clip)):
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            assert main(["classify", what, "--json"]) == 0
        obj = json.loads(buf.getvalue())
        obj = obj[0] if isinstance(obj, list) else obj
        answers[what] = [(m["class"], m.get("within")) for m in obj["matches"]]
    assert answers[name] == answers[str(out)] == answers[str(clip)], answers
    assert answers[name][0][0].startswith("wave_right_hand")
