"""scripts/evaluate.py: labelled clips in, confusion matrix and accuracy out."""

from __future__ import annotations

import csv
import json
import os
import sys
from pathlib import Path

import pytest

from motive.mocap import export_bvh
from motive.notation import read_paths

from _scripts import load_script

ROOT = Path(__file__).resolve().parents[1]
evaluate = load_script("evaluate")  # registered: the worker processes find classify_clip by module name

CLIPS = {
    "raise_right_hand_high": "raise_right_hand",
    "raise_left_hand_side": "raise_left_hand",
    "raise_both_hands_high": "raise_both_hands",
    "wave_right_hand_hello": "wave_right_hand",
    "wave_left_hand_hello": "wave_left_hand",
    "wave_both_hands_cheer": "wave_both_hands",
    "point_right_ahead": "none",
    "bow_polite": "none",
}


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    d = tmp_path_factory.mktemp("clips")
    doc = read_paths([ROOT / "library"])
    names = {e.name for e in doc.movements}
    rows = []
    for name, label in CLIPS.items():
        if name not in names:  # pragma: no cover - the library changed
            pytest.fail(f"library has no movement {name}")
        export_bvh(doc.get("movement", name).movement, d / f"{name}.bvh")
        rows.append({"file": f"{name}.bvh", "label": label, "style": "synthetic"})
    with (d / "labels.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, ["file", "label", "style"])
        w.writeheader()
        w.writerows(rows)
    return d


def test_library_exemplars_exported_as_bvh_are_recognised(folder, tmp_path, capsys):
    out = tmp_path / "matches.jsonl"
    assert evaluate.main([str(folder), "--workers", "1", "--jsonl", str(out), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["clips"] == len(CLIPS) and rep["errors"] == 0
    assert rep["accuracy"] == 1.0, rep["misclassified"]
    assert rep["confusion"]["wave_both_hands"] == {"wave_both_hands": 1}
    lines = [json.loads(x) for x in out.read_text().splitlines()]
    assert {x["file"] for x in lines} == {f"{n}.bvh" for n in CLIPS}
    assert all(x["ranked"] for x in lines if x["label"] != "none")


def test_text_report_has_the_matrix_and_speed(folder, capsys):
    assert evaluate.main([str(folder), "--workers", "2", "--limit", "3"]) == 0
    text = capsys.readouterr().out
    assert "confusion matrix" in text and "accuracy: 1.000 (3/3)" in text and "clips/s" in text


def test_report_counts_the_other_classes_reported_by_content(capsys):
    rows = [
        {"file": "w1.bvh", "label": "none", "content": "walk", "predicted": "none", "ranked": ["nod quickly", "nod", "bow"]},
        {"file": "w2.bvh", "label": "none", "content": "walk", "predicted": "none", "ranked": []},
        {"file": "r1.bvh", "label": "raise_right_hand", "predicted": "raise_right_hand",
         "ranked": ["raise_right_hand slowly", "raise_right_hand", "nod"]},
    ]
    for r in rows:
        r.update(seconds_read=0.0, seconds_classify=0.0, error=None)
    rep = evaluate.report(rows, wall=1.0, workers=1)
    walk = rep["other_classes"]["walk"]
    assert walk["clips"] == 2 and walk["top_ranked"] == {"nod": 1, "none": 1}
    assert walk["also_reported"] == {"nod": 0.5, "bow": 0.5}
    # grouped by label where there is no content column; the label's own class is not "other"
    assert rep["other_classes"]["raise_right_hand"]["also_reported"] == {"nod": 1.0}
    evaluate.print_report(rep)
    lines = capsys.readouterr().out.split("by content:")[1].splitlines()
    assert any(x.split()[:2] == ["walk", "2"] and "nod 50%" in x for x in lines), lines


def test_bad_labels_name_the_line(tmp_path):
    (tmp_path / "labels.csv").write_text("file,label\nmissing.bvh,raise_right_hand\n")
    with pytest.raises(SystemExit, match=r"labels.csv:2: no such clip"):
        evaluate.main([str(tmp_path)])
    (tmp_path / "labels.csv").write_text("file,label\nx.bvh,jump\n")
    with pytest.raises(SystemExit, match=r"labels.csv:2: unknown label 'jump'"):
        evaluate.main([str(tmp_path)])


DATA = Path(os.environ.get("MOTIVE_SHARED_DATA", ROOT.parent / "shared" / "data")) / "bandai-dev"


@pytest.mark.skipif(not (DATA / "labels.csv").is_file(), reason=f"{DATA} not present (set MOTIVE_SHARED_DATA)")
def test_bandai_development_clips_reach_the_target(capsys):
    assert evaluate.main([str(DATA), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["clips"] == 295 and rep["errors"] == 0
    assert rep["accuracy"] >= 0.95, rep["misclassified"]
