"""Paths and joint limits through the text format, the store and the CLI."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from motive import default_body, sample
from motive.cli import main
from motive.notation import NotationError, read_file, read_text
from motive.notation.writer import dumps
from motive.paths import Cone, Waypoints

LIB = Path(__file__).resolve().parents[1] / "library"


def test_paths_read_write_read():
    doc = read_file(LIB / "paths.toml", check_refs=False)
    again = read_text(dumps(doc.movements))
    assert [e.movement for e in doc.movements] == [e.movement for e in again.movements]
    circle = next(e for e in doc.movements if e.name == "arm_circle").movement
    step = circle["right_shoulder"][0].movement
    assert isinstance(step.path, Cone) and step.path.half_angle == pytest.approx(math.radians(30)) and step.path.turns == 2
    via = next(e for e in doc.movements if e.name == "arm_forward_via_side").movement
    assert isinstance(via["right_shoulder"][0].movement.path, Waypoints)


def test_fig_4_1_pair_from_the_library_ends_alike():
    doc = read_file(LIB / "paths.toml", check_refs=False)
    by = {e.name: e.movement for e in doc.movements}
    a, b = sample(by["arm_forward_direct"], rate=20), sample(by["arm_forward_via_side"], rate=20)
    np.testing.assert_allclose(a.position("right_wrist")[-1], b.position("right_wrist")[-1], atol=1e-9)
    assert np.linalg.norm(a.position("right_wrist")[20] - b.position("right_wrist")[20]) > 0.2


def test_bad_path_is_reported_with_file_line_and_key():
    text = """format = 1
[movement.bad]
right_shoulder = [
  {path = {kind = "cone", half_angle = "200deg"}, duration = 1},
]
"""
    with pytest.raises(NotationError) as err:
        read_text(text, "lib.toml")
    msg = str(err.value)
    assert "lib.toml:" in msg and "right_shoulder[0]" in msg and "below pi" in msg


def test_body_limits_round_trip_and_default_matches_code():
    doc = read_file(LIB / "body.toml", check_refs=False)
    bodies = {e.name: e.body for e in doc.bodies}
    assert bodies["default"] == default_body()
    assert bodies["stiff_right_shoulder"].limits["right_shoulder"].flexion[1] == pytest.approx(math.pi / 2)
    again = read_text(dumps(doc.bodies))
    assert [e.body for e in again.bodies] == [e.body for e in doc.bodies]
    with pytest.raises(NotationError, match="unknown axis"):
        read_text("""format = 1
[body.b]
limbs = [{name = "a", joints = ["r", "s"], offsets = [[0, 1, 0]]}]
[body.b.limits]
s = {twist = [0, 1]}
""", "b.toml")


def test_feasible_for_cli(tmp_path, capsys):
    db = str(tmp_path / "lib.db")
    assert main(["db", "init", "--db", db]) == 0
    assert main(["db", "load", str(LIB), "--db", db]) == 0
    capsys.readouterr()
    assert main(["query", "--feasible-for", "stiff_right_shoulder", "--db", db, "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert "raise_right_hand_high" in rep["infeasible"] and "salute" in rep["feasible"]
    v = rep["infeasible"]["raise_right_hand_high"][0]
    assert v["joint"] == "right_shoulder" and v["movement"] == "flexion" and v["limit_deg"] == pytest.approx(90)
    assert "raise_left_hand_high" in rep["feasible"]
    # the sideways route to the front needs the shoulder out to 90 degrees and beyond
    assert "reach_forward_through_the_side" in rep["unreachable_classes"]
    # a hand can still be raised by bending the elbow, with the upper arm below 90 degrees
    assert "raise_right_hand" in rep["reachable_classes"] and "raise_left_hand" in rep["reachable_classes"]
    assert main(["query", "--feasible-for", "default", "--db", db, "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["infeasible"] == {} and rep["unreachable_classes"] == []
    assert main(["query", "--admits", "arm_circle", "--db", db, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["admitted_by"] == ["arm_circle", "arm_circles_any"]
