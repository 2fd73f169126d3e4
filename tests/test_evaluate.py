"""scripts/evaluate.py: labelled clips in, confusion matrix and accuracy out."""

from __future__ import annotations

import csv
import math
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


# ------------------------------------------------------------------ dataset descriptions (issue 20, point 5)

KNOWN = ("raise_right_hand", "wave_right_hand", "wave_left_hand", "clap", "bow")


def _desc(tmp_path, text, name="d.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


GOOD = '''name = "toy"
folder = "toy"
glob = "*.txt"
[labels]
from = "regex"
pattern = '^a(?P<label>\\d\\d)_s(?P<subject>\\d\\d)\\.txt$'
[reader]
skeleton = "kinect-v1"
rate = 15
[classes]
"01" = ["wave_right_hand", "wave_left_hand"]
"02" = "clap"
"03" = "none"
'''


@pytest.mark.parametrize("old, new, key, why", [
    ('glob = "*.txt"', 'glob = "*.txt"\nfolders = "x"', "folders", "did you mean 'folder'"),
    ('from = "regex"', 'from = "regexp"', "labels.from", "did you mean 'regex'"),
    ('"02" = "clap"', '"02" = "clapp"', "classes.02", "unknown class 'clapp'; did you mean 'clap'"),
    ('"02" = "clap"', '"02" = ["clap", "none"]', "classes.02", "cannot be one of several"),
    ("(?P<label>\\d\\d)", "(\\d\\d)", "labels.pattern", "no group (?P<label>"),
    ("rate = 15", "rate = -1", "reader.rate", "not a positive number"),
    ("rate = 15", "rates = 15", "reader.rates", "did you mean 'rate'"),
    ('name = "toy"\n', "", "name", "missing"),
    ('glob = "*.txt"', 'glob = "*.txt"\nby = "subjet"', "by", "did you mean 'subject'"),
])
def test_finding_bad_description_is_one_error_naming_the_file_and_key(tmp_path, old, new, key, why):
    assert old in GOOD
    p = _desc(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises(SystemExit) as e:
        evaluate.load_description(p, KNOWN)
    msg = str(e.value)
    assert msg.startswith(f"evaluate: {p}: {key}:") and why in msg and "\n" not in msg, msg


def test_finding_description_not_toml_names_the_file(tmp_path):
    p = _desc(tmp_path, "name = \n")
    with pytest.raises(SystemExit, match=rf"evaluate: {p}: not TOML"):
        evaluate.load_description(p, KNOWN)


def test_finding_labels_by_regex_on_the_file_name(tmp_path):
    d = evaluate.load_description(_desc(tmp_path, GOOD), KNOWN)
    assert d.classes == {"01": ("wave_right_hand", "wave_left_hand"), "02": ("clap",), "03": ("none",)}
    assert d.candidates == ("wave_right_hand", "wave_left_hand", "clap") and d.reader == {"skeleton": "kinect-v1", "rate": 15}
    (tmp_path / "toy").mkdir()
    for n in ("a01_s02.txt", "a03_s10.txt", "notes.md"):
        (tmp_path / "toy" / n).write_text("")
    items = evaluate.read_items(d, tmp_path)
    assert [(Path(i["path"]).name, i["label"], i["subject"]) for i in items] == [("a01_s02.txt", "01", "02"),
                                                                                ("a03_s10.txt", "03", "10")]
    (tmp_path / "toy" / "a04_s01.txt").write_text("")  # a label [classes] does not map
    with pytest.raises(SystemExit, match=r"a04_s01.txt: label '04' is not in \[classes\]"):
        evaluate.read_items(d, tmp_path)
    (tmp_path / "toy" / "a04_s01.txt").rename(tmp_path / "toy" / "b01.txt")
    with pytest.raises(SystemExit, match=r"b01.txt: the file name does not match labels.pattern"):
        evaluate.read_items(d, tmp_path)


def test_finding_set_label_is_right_for_either_hand():
    d = evaluate.Description("toy", "toy.toml", "toy", "*", "regex", {}, {"01": ("wave_right_hand", "wave_left_hand"),
                             "03": ("none",)}, ("wave_right_hand", "wave_left_hand", "clap"))
    rows = [{"file": f, "label": lab, "predicted": p, "ranked": [p] if p != "none" else [], "error": None,
             "seconds_read": 0.0, "seconds_classify": 0.0}
            for f, lab, p in (("a", "01", "wave_left_hand"), ("b", "01", "wave_right_hand"), ("c", "01", "clap"),
                              ("d", "03", "none"), ("e", "03", "clap"))]
    rep = evaluate.report(rows, 1.0, 1, desc=d)
    assert rep["accuracy"] == 3 / 5 and rep["accuracy_gestures"] == 2 / 3 and rep["accuracy_none"] == 1 / 2
    wave = rep["per_class"]["wave_right_hand|wave_left_hand"]
    assert wave == {"precision": 1.0, "recall": 2 / 3, "support": 3}
    assert rep["confusion"]["01"] == {"wave_left_hand": 1, "wave_right_hand": 1, "clap": 1}
    assert {(x["label"], x["predicted"]) for x in rep["top_confusions"]} == {("01", "clap"), ("03", "clap")}


def test_finding_utkinect_segments_including_the_one_without_an_end():
    text = "s01_e01\nwalk: 252 390\ncarry: 1016\nthrow: 1434 1488\n\ns10_e02\nwalk: 96 220\ncarry:  NaN NaN\npush: 1944 1994 \n"
    table = evaluate.parse_segments(text)
    assert list(table) == ["s01_e01", "s10_e02"]
    assert table["s01_e01"][0] == ("walk", 252.0, 390.0)
    assert table["s01_e01"][1][0] == "carry" and table["s01_e01"][1][1] == 1016 and math.isnan(table["s01_e01"][1][2])
    segs, notes = evaluate.segments_of(table["s01_e01"], 190.0, 30.0, 70.0)
    assert [(s.label, round(s.start, 3), round(s.end, 3)) for s in segs] == [
        ("walk", round(62 / 30, 3), round(200 / 30, 3)), ("carry", round(826 / 30, 3), round(1244 / 30, 3)),
        ("throw", round(1244 / 30, 3), round(1298 / 30, 3))]
    assert notes == [f"carry: no end frame, taken to end at {1244 / 30:.1f} s"]
    segs, notes = evaluate.segments_of(table["s10_e02"], 90.0, 30.0, 100.0)
    assert [s.label for s in segs] == ["walk", "push"] and notes == ["carry: no frame range, left out"]
    # the last segment without an end ends with the recording
    segs, _ = evaluate.segments_of([("walk", 100.0, math.nan)], 100.0, 30.0, 12.5)
    assert (segs[0].start, segs[0].end) == (0.0, 12.5)
    with pytest.raises(SystemExit, match=r"actionLabel.txt:2: frame numbers must be numbers"):
        evaluate.parse_segments("s01_e01\nwalk: 1 x\n")
    with pytest.raises(SystemExit, match=r"actionLabel.txt:1: an action before any recording"):
        evaluate.parse_segments("walk: 1 2\n")


def test_finding_spotting_matches_spans_to_segments_and_counts_the_rest():
    classes = {"waveHands": ("wave_both_hands",), "clapHands": ("clap",), "push": ("none",)}
    d = evaluate.Description("utk", "utk.toml", "utk", "*", "segments", {}, classes, ("wave_both_hands", "clap", "bow"))
    segs = [{"label": "waveHands", "start": 10.0, "end": 20.0}, {"label": "push", "start": 30.0, "end": 34.0},
            {"label": "clapHands", "start": 40.0, "end": 46.0}]
    found = [
        {"name": "wave_both_hands", "start": 11.0, "end": 15.0},  # inside: matches
        {"name": "wave_both_hands", "start": 14.0, "end": 21.0},  # 6 of 7 s inside: a second fragment
        {"name": "clap", "start": 12.0, "end": 14.0},  # in the wave segment, the wrong class: not false in the rest
        {"name": "bow", "start": 30.0, "end": 33.0},  # over the push, which holds no gesture: false
        {"name": "clap", "start": 45.0, "end": 50.0},  # 1 of 5 s inside the clap: no match, and false in the rest
        {"name": "bow", "start": 58.0, "end": 59.0},  # false
    ]
    assert evaluate.match_segments(segs, found, classes) == [0, 0, None, None, None, None]
    sp = evaluate.spotting([{"path": "r.txt", "duration": 60.0, "segments": segs, "found": found}], d)
    assert sp["per_class"]["wave_both_hands"] == {"precision": 1.0, "recall": 1.0, "fragments": 1, "segments": 1,
                                                  "found": 2, "matched_spans": 2, "segments_found": 1}
    assert sp["per_class"]["clap"]["precision"] == 0.0 and sp["per_class"]["clap"]["recall"] == 0.0
    assert sp["precision"] == 2 / 4 and sp["recall"] == 1 / 2
    # the rest: 60 s less the wave and clap segments (16 s); the push is rest
    assert sp["rest_minutes"] == pytest.approx(44 / 60) and sp["false_spans"] == 3
    assert sp["false_per_minute"] == pytest.approx(3 / (44 / 60)) and sp["false_classes"] == {"bow": 2, "clap": 1}
    assert sp["false_per_recording"] == {"r": 3}


def test_finding_compare_flags_the_dataset_that_got_worse():
    def rep(acc, fpm=None):
        r = {"dataset": "x", "clips": 10, "errors": 0, "accuracy": acc, "accuracy_gestures": acc, "accuracy_none": 1.0}
        if fpm is not None:
            r["spotting"] = {"precision": 0.5, "recall": 0.5, "false_per_minute": fpm}
        return r

    before = {"a": rep(0.8), "b": rep(0.5, 2.0)}
    lines, worse = evaluate.compare(before, {"a": rep(0.9), "b": rep(0.5, 3.0)})
    assert worse == ["b"]
    assert "accuracy 0.800 -> 0.900 (+0.100)" in lines[0] and "WORSE" not in lines[0]
    assert lines[1].endswith("WORSE: false_per_minute")
    lines, worse = evaluate.compare(before, {"a": rep(0.7)})
    assert worse == ["a"] and lines[-1] == "b: not in this run"


def test_finding_shipped_descriptions_share_one_set_of_candidates():
    descs = evaluate.shipped_descriptions()
    assert {d.name for d in descs} == {"bandai-dev", "msr-action3d", "utkinect"}
    cands = {d.candidates for d in descs}
    assert len(cands) == 1
    union = set(next(iter(cands)))
    for d in descs:
        assert set(evaluate.mapped(d.classes)) <= union
    assert {"punch", "clap", "bow", "run_arm_swing", "walk_arm_swing", "wave_both_hands"} <= union
    msr = next(d for d in descs if d.name == "msr-action3d")
    assert msr.classes["01"] == ("wave_right_hand", "wave_left_hand") and msr.reader == {"skeleton": "kinect-v1", "rate": 15}


SHARED = DATA.parent


def _slice(name):
    if not (SHARED / name).is_dir():
        pytest.skip(f"{SHARED / name} not present (set MOTIVE_SHARED_DATA)")
    return evaluate.find_description(name)


def test_finding_bandai_slice_runs_through_its_description():
    d = _slice("bandai-dev")
    items = evaluate.read_items(d, SHARED)
    assert len(items) == 295
    picked = [next(i for i in items if i["content"] == c) for c in ("raise-up-right-hand", "wave-both-hands", "run", "kick")]
    rep, rows = evaluate.run(d, picked, 1)
    assert rep["clips"] == 4 and rep["errors"] == 0 and 0.0 <= rep["accuracy"] <= 1.0
    # the raise and the wave (0.997 over the full set today) are right
    assert [r["predicted"] for r in rows[:2]] == ["raise_right_hand", "wave_both_hands"], rows[:2]


def test_finding_msr_slice_reads_keypoints_and_reports_the_lost_clip():
    d = _slice("msr-action3d")
    items = evaluate.read_items(d, SHARED)
    assert len(items) == 567 and {i["label"] for i in items} == set(d.classes)
    picked = [i for i in items if Path(i["path"]).name in
              ("a01_s01_e01_skeleton3D.txt", "a10_s01_e01_skeleton3D.txt", "a13_s01_e01_skeleton3D.txt",
               "a13_s09_e02_skeleton3D.txt", "a16_s01_e01_skeleton3D.txt", "a03_s01_e01_skeleton3D.txt")]
    rep, rows = evaluate.run(d, picked, 1)
    assert rep["clips"] == 6 and 0.0 <= rep["accuracy"] <= 1.0
    # a13_s09_e02 is all zeros (its README): one error of its own, the others read
    assert [r["file"] for r in rows if r["error"]] == ["a13_s09_e02_skeleton3D.txt"]
    assert "no frame holds a skeleton" in next(r["error"] for r in rows if r["error"])
    assert all(r["frames"] > 10 for r in rows if not r["error"])


def test_finding_utkinect_slice_spots_over_a_whole_recording():
    d = _slice("utkinect")
    items = evaluate.read_items(d, SHARED)
    assert len(items) == 20
    rep, rows = evaluate.run(d, items[:1], 1)
    sp = rep["spotting"]
    assert rep["clips"] == 10 and rep["errors"] == 0 and not rep["recording_errors"]
    assert [r["label"] for r in rows] == ["walk", "sitDown", "standUp", "pickUp", "carry", "throw", "push", "pull",
                                          "waveHands", "clapHands"]
    # the segments lie inside the recording, in its own seconds
    assert all(0.0 <= r["start"] < r["end"] <= 70.5 for r in rows)
    for v in (rep["accuracy"], sp["precision"], sp["recall"]):
        assert v is None or 0.0 <= v <= 1.0
    assert sp["recordings"] == 1 and sp["rest_minutes"] > 0.5 and sp["false_per_minute"] >= 0.0


def test_finding_all_datasets_table_json_and_compare(tmp_path, capsys):
    if not all((SHARED / n).is_dir() for n in ("bandai-dev", "msr-action3d", "utkinect")):
        pytest.skip(f"{SHARED} lacks one of the datasets (set MOTIVE_SHARED_DATA)")
    assert evaluate.main(["--all", "--limit", "1", "--workers", "1", "--data", str(SHARED), "--json"]) == 0
    saved = capsys.readouterr().out
    reps = json.loads(saved)["datasets"]
    assert set(reps) == {"bandai-dev", "msr-action3d", "utkinect"} and "spotting" in reps["utkinect"]
    before = tmp_path / "before.json"
    before.write_text(saved)
    assert evaluate.main(["--all", "--limit", "1", "--workers", "1", "--data", str(SHARED), "--compare", str(before)]) == 0
    out = capsys.readouterr().out
    head = out.splitlines()[0].split()
    assert head[:4] == ["dataset", "clips", "errors", "accuracy"]
    assert f"against {before}:" in out and "WORSE" not in out  # the same clips, the same figures
    assert sum(x.strip().startswith(("bandai-dev:", "msr-action3d:", "utkinect:")) for x in out.splitlines()) == 3


def test_finding_dataset_option_names_what_is_wrong(tmp_path):
    with pytest.raises(SystemExit, match=r"no dataset description 'msr-action'; did you mean 'msr-action3d'\?"):
        evaluate.main(["--dataset", "msr-action"])
    bad = _desc(tmp_path, GOOD.replace('"02" = "clap"', '"02" = "clapp"'))
    with pytest.raises(SystemExit, match=rf"^evaluate: {bad}: classes.02: unknown class 'clapp'; did you mean 'clap'\?"):
        evaluate.main(["--dataset", str(bad)])
    with pytest.raises(SystemExit, match=r"give one of FOLDER, --dataset NAME or --all"):
        evaluate.main(["--all", "--dataset", "utkinect"])
    with pytest.raises(SystemExit, match=rf"--compare {tmp_path / 'nope.json'}: No such file"):
        evaluate.main(["--all", "--compare", str(tmp_path / "nope.json")])


def test_floor_msr_bends_are_bows_and_kicks_and_swings_mostly_not():
    """A regression floor on a slice of msr-action3d (subjects 1-5): its bends stay bows, and its kicks and
    racket swings, whose trunk leans to the side as much as forward, are mostly not (the rival trunk_sway:
    30 of these 50 were bows before it, 15 with it). 12 of the 15 bends were bows before a bow had to
    return the hips where they were, 9 since: in three the bow's events end at the bottom of the bend,
    where the legs' points are mistracked (docs/evaluation.md)."""
    d = _slice("msr-action3d")
    items = [i for i in evaluate.read_items(d, SHARED) if Path(i["path"]).name[4:7] in ("s01", "s02", "s03", "s04", "s05")]
    _, bends = evaluate.run(d, [i for i in items if i["label"] == "13"], 1)
    _, others = evaluate.run(d, [i for i in items if i["label"] in ("14", "15", "17", "18")], 1)
    assert len(bends) == 15 and len(others) == 50
    assert sum(r["predicted"] == "bow" for r in bends) >= 9
    assert sum(r["predicted"] == "bow" for r in others) <= 20
