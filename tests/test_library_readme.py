"""library/README.md's class example is a class that loads and classifies (issue 21: it was invalid)."""

from __future__ import annotations

import re
from pathlib import Path

from motive.kinematics import sample
from motive.notation import read_paths
from motive.operations import scale_time
from motive.recognition import Recogniser
from motive.recognition.classes import load_classes
from motive.resources import LIBRARY_DIR

README = Path(__file__).resolve().parents[1] / "library" / "README.md"


def test_finding_library_readme_class_example_loads_and_classifies(tmp_path):
    blocks = [b for b in re.findall(r"```toml\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
              if "[class.raise_right_hand_very_slowly]" in b]
    assert len(blocks) == 1, "library/README.md should show the very-slow raise as its first class example"
    (tmp_path / "example.toml").write_text(blocks[0], encoding="utf-8")
    rec = Recogniser(load_classes([LIBRARY_DIR, tmp_path / "example.toml"]))
    mv = read_paths([LIBRARY_DIR]).get("movement", "raise_right_hand_slow").movement
    assert sample(mv).times[-1] < 6.0  # the shipped slow raise: slowly, not very slowly
    assert "raise_right_hand_very_slowly" not in rec.classify(mv).names
    slower = scale_time(mv, 2.5)
    assert sample(slower).times[-1] >= 6.0
    assert "raise_right_hand_very_slowly" in rec.classify(slower).names
