"""Writing into an existing library file keeps its comments, layout and order (tomlkit)."""

from __future__ import annotations

import dataclasses
import filecmp
import shutil
from pathlib import Path

from motive.cli import main
from motive.notation import read_text
from motive.notation.writer import dumps, merge_text, write_file

REPO = Path(__file__).resolve().parent.parent

TEXT = '''# my gestures: written by hand
format = 1

# a nod, twice as fast as the shipped one
[movement.quick_nod]
description = "A quick nod."
neck = [
  {angle = "20deg", axis = "-x", interp = "ease_in_out", duration = 0.25},  # down
  {angle = "-20deg", axis = "-x", interp = "ease_in_out", duration = 0.25},  # and up
]

# shake: no
[movement.shake]
description = "Head shaken."
neck = [{angle = "30deg", axis = "y", duration = 0.3}]

[pose.bent]  # elbows bent
right_elbow = {quat = [0.7071067811865476, -0.7071067811865476, 0.0, 0.0]}
'''


def _dicts(entries):
    return sorted((e.kind, e.name, repr(e.to_dict())) for e in entries)


def test_unchanged_entries_keep_their_text():
    entries = read_text(TEXT, check_refs=False).entries
    assert merge_text(TEXT, entries) == TEXT


def test_changed_added_and_removed_entries():
    old = read_text(TEXT, check_refs=False).entries
    nod, shake, pose = old
    changed = dataclasses.replace(shake, description="Head shaken, slowly.")
    new = dataclasses.replace(nod, name="nod_again")
    out = merge_text(TEXT, [changed, pose, new])
    assert out is not None
    assert "# my gestures: written by hand" in out and "# shake: no" in out and "# elbows bent" in out
    assert "quick_nod" not in out.split("# shake: no")[1]  # removed
    assert '"Head shaken, slowly."' in out
    assert out.index("[movement.shake]") < out.index("[movement.nod_again]")  # new entries after the old ones
    assert _dicts(read_text(out, check_refs=False).entries) == _dicts([changed, pose, new])


def test_scattered_tables_still_come_out_right():
    text = TEXT + '\n[movement.late]\nneck = [{angle = "5deg", axis = "x", duration = 1}]\n'
    old = read_text(text, check_refs=False).entries
    wanted = [dataclasses.replace(e, description="changed") if e.name == "late" else e for e in old]
    out = merge_text(text, wanted)
    result = out if out is not None else dumps(wanted)
    assert _dicts(read_text(result, check_refs=False).entries) == _dicts(wanted)


def test_broken_file_is_not_merged():
    assert merge_text("this is = = not toml", read_text(TEXT, check_refs=False).entries) is None


def test_write_file_updates_in_place(tmp_path):
    f = tmp_path / "mine.toml"
    f.write_text(TEXT)
    entries = read_text(TEXT, check_refs=False).entries
    write_file(f, entries[:2], header="exported")
    text = f.read_text()
    assert text.startswith("# my gestures: written by hand") and "[pose.bent]" not in text
    new = tmp_path / "new.toml"
    write_file(new, entries, header="exported")
    assert new.read_text().startswith("# exported\nformat = 1\n")


def test_export_over_the_loaded_folder_keeps_every_comment(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("MOTIVE_DB", str(tmp_path / "lib.db"))
    copy = tmp_path / "library"
    shutil.copytree(REPO / "library", copy)
    assert main(["db", "load", str(copy)]) == 0
    assert main(["export", str(copy)]) == 0
    capsys.readouterr()
    same, diff, _ = filecmp.cmpfiles(REPO / "library", copy, [p.name for p in (REPO / "library").glob("*.toml")], shallow=False)
    assert not diff and len(same) >= 8
    # and a re-load finds nothing changed
    assert main(["db", "load", str(copy), "--json"]) == 0
    assert '"added": 0' in capsys.readouterr().out


def test_export_into_an_empty_folder_keeps_every_comment(tmp_path, capsys, monkeypatch):
    """The database keeps each loaded file's text: a round trip through it alone loses no comment."""
    monkeypatch.setenv("MOTIVE_DB", str(tmp_path / "lib.db"))
    assert main(["db", "load", str(REPO / "library")]) == 0
    out = tmp_path / "out"
    assert main(["export", str(out)]) == 0
    capsys.readouterr()
    names = [p.name for p in (REPO / "library").glob("*.toml")]
    same, diff, missing = filecmp.cmpfiles(REPO / "library", out, names, shallow=False)
    assert not diff and not missing and len(same) >= 8
    # a changed entry keeps the comments of its file, and so does every other entry there
    from motive.store import Library
    with Library(str(tmp_path / "lib.db")) as lib:
        src = next(x.source for x in lib.list("movement") if x.name == "salute")
        lib.add(dataclasses.replace(lib.movement("salute"), description="A changed salute."), source=src)
    again = tmp_path / "again"
    assert main(["export", str(again)]) == 0
    capsys.readouterr()
    text = (again / src).read_text()
    assert '"A changed salute."' in text
    comments = [line for line in (REPO / "library" / src).read_text().splitlines() if line.lstrip().startswith("#")]
    assert [line for line in text.splitlines() if line.lstrip().startswith("#")] == comments


def test_a_changed_entry_keeps_the_comments_of_its_unchanged_keys():
    nod, shake, pose = read_text(TEXT, check_refs=False).entries
    out = merge_text(TEXT, [dataclasses.replace(nod, description="Quicker."), shake, pose])
    assert '"Quicker."' in out
    assert '{angle = "20deg", axis = "-x", interp = "ease_in_out", duration = 0.25},  # down' in out
    assert out.replace('"Quicker."', '"A quick nod."') == TEXT


from hypothesis import given, settings, strategies as st  # noqa: E402

SHIPPED = {p.name: p.read_text(encoding="utf-8") for p in sorted((REPO / "library").glob("*.toml"))}


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(sorted(SHIPPED)), st.data())
def test_shipped_files_update_in_place(name, data):
    text = SHIPPED[name]
    entries = read_text(text, name, check_refs=False).entries
    keep = data.draw(st.lists(st.booleans(), min_size=len(entries), max_size=len(entries)))
    touch = data.draw(st.lists(st.booleans(), min_size=len(entries), max_size=len(entries)))
    wanted = [dataclasses.replace(e, description=f"changed {e.name}") if t else e
              for e, k, t in zip(entries, keep, touch) if k]
    out = merge_text(text, wanted, name)
    assert out is not None
    assert _dicts(read_text(out, name, check_refs=False).entries) == _dicts(wanted)
    # the comment lines of the file that were not about a removed entry are still there
    comments = [line for line in text.splitlines() if line.lstrip().startswith("#")]
    if all(keep):
        assert [line for line in out.splitlines() if line.lstrip().startswith("#")] == comments
