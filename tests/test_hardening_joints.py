"""Issue 13, finding 8: a movement naming an unknown joint is refused at load, whatever its body."""

from __future__ import annotations

import pytest

from motive.notation import NotationError, read_text
from motive.store import Library

BODY = '[body.stick]\nlimbs = [{name = "arm", joints = ["root", "right_elbow", "right_wrist"], offsets = [[0, -0.3, 0], [0, -0.3, 0]]}]\n'
STEP = '[{angle = "20deg", axis = "x", interp = "linear", duration = 1}]'


def _movement(joint: str, body: str | None) -> str:
    head = f'[movement.bend]\n{"body = " + repr(body).replace(chr(39), chr(34)) + chr(10) if body else ""}'
    return head + f"{joint} = {STEP}\n"


def test_unknown_joint_with_no_body_refused():
    with pytest.raises(NotationError) as ei:
        read_text(_movement("right_elbbow", None), "m.toml")
    assert str(ei.value) == ("m.toml:2: movement 'bend': right_elbbow: the default body (name another with body = \"...\") "
                             "has no joint 'right_elbbow'; did you mean 'right_elbow'?")
    assert read_text(_movement("right_elbow", None)).movements[0].movement.joints == ("right_elbow",)


def test_unknown_joint_in_pose_with_no_body_refused():
    with pytest.raises(NotationError, match="pose 'p': tail: the default body .* has no joint 'tail'"):
        read_text('[pose.p]\ntail = {angle = 0.1, axis = "x"}\n')


def test_unknown_joint_with_body_in_same_load_refused():
    with pytest.raises(NotationError, match="m.toml:6: movement 'bend': right_elbbow: body 'stick' has no joint 'right_elbbow'"):
        read_text(BODY + "\n" + _movement("right_elbbow", "stick"), "m.toml")


def test_unknown_joint_with_body_already_stored_refused(tmp_path):
    (tmp_path / "body.toml").write_text(BODY)
    (tmp_path / "bend.toml").write_text(_movement("right_elbbow", "stick"))
    with Library(f"sqlite:///{tmp_path / 'lib.db'}", create=True) as lib:
        lib.load([tmp_path / "body.toml"])
        with pytest.raises(NotationError) as ei:
            lib.load([tmp_path / "bend.toml"])
        assert f"{tmp_path / 'bend.toml'}:3: movement 'bend': right_elbbow: body 'stick' has no joint 'right_elbbow'" in str(ei.value)
        assert [e.name for e in lib.entries("movement")] == []
        (tmp_path / "bend.toml").write_text(_movement("right_elbow", "stick"))
        lib.load([tmp_path / "bend.toml"])
        assert [e.name for e in lib.entries("movement")] == ["bend"]
