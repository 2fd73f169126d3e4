"""``motive sample`` and the command's shared behaviour (help, JSON, one-line errors)."""

import json

import pytest

from motive.cli import main


def test_sample_salute_json(capsys, tmp_path, monkeypatch):
    monkeypatch.delenv("MOTIVE_DB", raising=False)
    assert main(["sample", "salute", "--every", "1", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert [r["t"] for r in rows] == [0, 1, 2, 3, 4, 5, 6, 7]
    assert rows[-1]["x"] > 0.1 and rows[-1]["z"] > 0.03  # across the chest, in front


def test_errors_are_one_line(capsys, tmp_path, monkeypatch):
    monkeypatch.delenv("MOTIVE_DB", raising=False)
    assert main(["sample", "salute", "--joint", "tail"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("motive: body 'default' has no joint 'tail'") and err.count("\n") == 1
    assert main(["sample", "salute", "--every", "0"]) == 1
    with pytest.raises(SystemExit) as e:
        main(["sample", "--help"])
    assert e.value.code == 0 and "--json" in capsys.readouterr().out
