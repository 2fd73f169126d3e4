"""scripts/calibration.py: the Brier score and reliability of the recogniser's probabilities."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _scripts import load_script  # noqa: E402

cal = load_script("calibration")


class _M:
    def __init__(self, name, p):
        self.name, self.probability = name, p


class _R:
    def __init__(self, *matches):
        self.matches = list(matches)


def test_a_class_takes_the_best_of_its_listings_and_zero_when_not_listed():
    """A manner's listing counts for its class; a class that refines another by name is not it."""
    r = _R(_M("clap quickly", 0.4), _M("clap", 0.7), _M("raise_right_hand_slowly", 0.9))
    assert cal.probabilities(r, ("clap", "raise_right_hand", "beckon")) == [0.7, 0.0, 0.0]


def test_brier_ece_and_bins_of_known_rows():
    rows = [{"truth": ("a",), "p": [1.0, 0.0]}, {"truth": ("b",), "p": [0.25, 0.75]}, {"truth": (), "p": [0.0, 0.0]},
            {"truth": ("a",), "p": None}]
    rep = cal.calibration(rows, ("a", "b"))
    assert rep["inputs"] == 3 and rep["pairs"] == 6 and rep["errors"] == 1
    # pairs (p, y): (1,1) (0,0) (.25,0) (.75,1) (0,0) (0,0)
    assert rep["brier"] == pytest.approx((0.25 ** 2 + 0.25 ** 2) / 6)
    assert rep["brier_never"] == pytest.approx(2 / 6)
    by = {b["lo"]: b for b in rep["bins"] if b["n"]}
    assert by[0.0]["n"] == 3 and by[0.0]["observed"] == 0.0
    assert by[0.2]["n"] == 1 and by[0.7]["n"] == 1 and by[0.9]["mean_p"] == 1.0
    assert rep["ece"] == pytest.approx((0.25 + 0.25) / 6)
    assert sum(b["n"] for b in rep["bins"]) == rep["pairs"]


def test_the_script_measures_a_small_suite_and_plots_it(tmp_path, capsys):
    out = tmp_path / "rel.png"
    assert cal.main(["--suite", "21", "--workers", "1", "--plot", str(out), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)["reports"]["style suite"]
    assert rep["inputs"] == 21 and rep["pairs"] == 21 * len(cal.SUITE_CANDIDATES)
    assert 0.0 <= rep["brier"] <= 1.0 and 0.0 <= rep["ece"] <= 1.0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*tmp*"))  # no temporary file left


def test_bad_arguments_are_refused_with_the_value_at_fault(tmp_path):
    with pytest.raises(SystemExit, match="labels.csv"):
        cal.main(["--suite", "0", str(tmp_path)])
    with pytest.raises(SystemExit, match="nothing to measure"):
        cal.main(["--suite", "0"])
    with pytest.raises(SystemExit, match="no folder"):
        cal.main(["--suite", "21", "--plot", str(tmp_path / "missing" / "x.png")])
    (tmp_path / "labels.csv").write_text("file,label\nnot-here.bvh,wave_right_hand\n")
    with pytest.raises(SystemExit, match="no labelled file"):
        cal.main(["--suite", "0", str(tmp_path)])
    with pytest.raises(SystemExit, match="segments of recordings"):
        cal.main(["--suite", "0", "--dataset", "utkinect", "--data", str(tmp_path)])
    with pytest.raises(SystemExit, match="no dataset description"):
        cal.main(["--suite", "0", "--dataset", "msr-action3e"])


@pytest.mark.skipif(not (cal.DATA / "msr-action3d").is_dir(), reason="msr-action3d is not here (../shared/data)")
def test_a_mapped_dataset_takes_its_description_truths(capsys):
    """MSR Action3D through its description: a high arm wave's true class is its mapped wave, an unmapped
    action has none; the report covers every clip of the slice (subject 1)."""
    from evaluate import find_description, read_items

    desc = find_description("msr-action3d")
    items = [it for it in read_items(desc, cal.DATA) if it.get("subject") == "01"][:12]
    rows = [cal._clip_item((it["path"], tuple(c for c in desc.classes[it["label"]] if c != "none"),
                            desc.candidates, desc.reader)) for it in items]
    rep = cal.calibration(rows, desc.candidates)
    assert rep["inputs"] + rep["errors"] == len(items) and rep["pairs"] == rep["inputs"] * len(desc.candidates)
    assert any(r["truth"] for r in rows) and any(not r["truth"] for r in rows)
