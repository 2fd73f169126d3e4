"""The top-level Python API as the README presents it."""

from __future__ import annotations

import pydoc
import subprocess
import sys
from pathlib import Path

import pytest

import motive


def test_help_shows_the_guide_not_every_class():
    text = pydoc.render_doc(motive, renderer=pydoc.plaintext)
    assert len(text.splitlines()) < 200
    assert "The vocabulary, all importable from ``motive``" in text
    assert "class Body(" not in text and "class SuperMovement(" not in text


def test_the_vocabulary_is_importable_and_named_in_the_guide():
    for name in motive.VOCABULARY:
        assert hasattr(motive, name), name
        assert name in motive.__doc__, f"the guide does not name {name}"


def test_star_import_keeps_the_vocabulary():
    """``from motive import *`` gives the model's vocabulary; the recogniser's two names are imported by name."""
    code = ("from motive import *; import motive; "
            "print([n for n in motive.VOCABULARY if n not in globals() and n not in motive.LAZY])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "[]"
    assert set(motive.LAZY) == {"classify", "find"} <= set(motive.VOCABULARY)


def test_classify_and_find_are_functions_imported_on_first_use():
    code = ("import sys, motive; before = 'motive.recognition' in sys.modules; "
            "from motive import classify, find; print(before, callable(classify), callable(find), "
            "'motive.recognition' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "False True True True"


def test_repl_namespace_has_the_vocabulary_and_the_library(tmp_path, monkeypatch):
    from motive.repl import namespace
    from motive.resources import LIBRARY_DIR
    from motive.store import Library

    monkeypatch.setenv("MOTIVE_DB", str(tmp_path / "lib.db"))
    with Library(create=True) as lib:
        lib.load([LIBRARY_DIR])
    ns = namespace()
    try:
        assert all(ns[n] is getattr(motive, n) for n in motive.VOCABULARY)
        assert ns["library"]["salute"].movement.joints == ("right_elbow", "right_shoulder")
        assert "wave_right_hand" in ns["library"]
    finally:
        ns["library"].close()


def test_default_database_is_in_the_platform_data_folder(tmp_path, monkeypatch):
    import platformdirs

    from motive.store.engine import default_url, resolve_url

    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path))
    assert default_url() == f"sqlite:///{tmp_path / 'motive' / 'library.db'}"  # $XDG_DATA_HOME honoured on Linux
    assert default_url() == f"sqlite:///{platformdirs.user_data_path('motive', appauthor=False) / 'library.db'}"
    monkeypatch.setenv("MOTIVE_DB", str(tmp_path / "other.db"))
    assert resolve_url() == f"sqlite:///{tmp_path / 'other.db'}"


def test_texts_say_where_the_default_database_is():
    """The default folder is platformdirs' user data dir; ``$XDG_DATA_HOME`` is where it is on Linux only.

    Every docstring, help text and README line that names ``$XDG_DATA_HOME`` says
    so (the store's docstrings gave it as the one place, for every platform).
    """
    import re

    repo = Path(__file__).resolve().parent.parent
    files = [*sorted((repo / "motive").rglob("*.py")), repo / "README.md"]
    wrong = []
    for f in files:
        text = f.read_text(encoding="utf-8")
        for m in re.finditer(r"\$XDG_DATA_HOME", text):
            near = " ".join(text[max(0, m.start() - 200):m.end() + 200].split())
            if "XDG_RUNTIME_DIR" not in near and "Linux" not in near:
                wrong.append(f"{f.relative_to(repo)}: ...{near}...")
    assert not wrong, "\n".join(wrong)
    import motive.store

    for doc in (motive.store.__doc__, motive.store.Library.__doc__):
        assert "user data" in doc and "platformdirs" in doc


def test_finding_repl_reads_the_library_by_the_rule(tmp_path, monkeypatch, capsys):
    """Issue 22's one rule for which library: the prompt's ``library`` follows it as every command does."""
    from motive.cli import CommandError, print_notes
    from motive.repl import namespace

    monkeypatch.delenv("MOTIVE_DB", raising=False)
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    ns = namespace()  # no library yet: the shipped files, in memory, with the note
    try:
        assert "salute" in ns["library"] and "wave_right_hand" in ns["library"]
    finally:
        ns["library"].close()
    print_notes()
    assert "reading the shipped library files" in capsys.readouterr().err
    assert not (tmp_path / "data" / "motive" / "library.db").exists()  # nothing created
    with pytest.raises(CommandError, match="no motive library at"):
        namespace(str(tmp_path / "missing.db"))  # a named library must exist
