"""Every example in README.md and in the documentation pages (docs/*.md) runs.

Each file is read on its own, as a reader would follow it:

* its ```python blocks run in order, in one namespace, as a reader would type them;
* the lines of its ```sh / ```console blocks (``$ `` stripped in console blocks)
  run through :func:`motive.cli.main` in a temporary folder with an empty data
  folder (one of each per file), in order, so ``motive db init`` before
  ``motive db load`` works as written, and a file a Python block writes is
  there for the shell lines after it; every such line must be a ``motive`` command;
* a block directly preceded by ``<!-- readme-test: needs open3d -->`` runs
  only when open3d can be imported, ``<!-- readme-test: needs data -->`` only
  when ``../shared/data`` is beside the checkout, and ``<!-- readme-test: skip
  REASON -->`` is not run (say why: it installs software, takes minutes...).

Untagged fences (diagrams, output) are not examples.
"""

from __future__ import annotations

import re
import shlex
from dataclasses import dataclass
from pathlib import Path

import pytest

from motive.cli import main

REPO = Path(__file__).resolve().parent.parent
README = REPO / "README.md"
#: The files whose examples run: the README, then every page of the documentation site.
FILES = [README, *sorted((REPO / "docs").glob("*.md"))]
DATA = REPO.parent / "shared" / "data"
SHELL = {"sh", "shell", "bash", "console"}

_FENCE = re.compile(r"(?:<!--\s*readme-test:\s*(?P<mark>[^>]*?)\s*-->\s*\n)?```(?P<lang>[\w-]*)\n(?P<body>.*?)```",
                    re.DOTALL)


@dataclass(frozen=True)
class Block:
    lang: str
    body: str
    mark: str
    line: int
    file: str = "README.md"

    @property
    def id(self) -> str:
        return f"{self.file}:{self.line}:{self.lang}"


def blocks(path: Path = README) -> list[Block]:
    """The example blocks of one Markdown file, in order."""
    text = path.read_text(encoding="utf-8")
    name = path.relative_to(REPO).as_posix()
    out = []
    for m in _FENCE.finditer(text):
        lang = m["lang"].lower()
        if lang == "python" or lang in SHELL:
            out.append(Block(lang, m["body"], (m["mark"] or "").strip(), text.count("\n", 0, m.start("body")), name))
    return out


def all_blocks() -> list[Block]:
    """Every example block of every file in :data:`FILES`, file by file."""
    return [b for path in FILES for b in blocks(path)]


def _open3d_problem() -> str | None:
    try:
        from motive.view._o3d import open3d

        open3d()
    except Exception as exc:  # noqa: BLE001 - ViewUnavailable or a broken install
        return str(exc)
    return None


def _check_mark(block: Block) -> None:
    mark = block.mark
    if not mark:
        return
    if mark.startswith("skip"):
        reason = mark[4:].strip()
        assert reason, f"{block.id}: say why the example is skipped"
        pytest.skip(f"{block.id}: {reason}")
    if mark == "needs open3d":
        problem = _open3d_problem()
        if problem:
            pytest.skip(f"{block.id} needs open3d: {problem}")
        return
    if mark == "needs data":
        if not DATA.is_dir():
            pytest.skip(f"{block.id} needs {DATA}")
        return
    raise AssertionError(f"{block.id}: unknown readme-test mark {mark!r} (skip REASON, needs open3d, needs data)")


def _commands(block: Block) -> list[list[str]]:
    out = []
    for raw in block.body.splitlines():
        line = raw.strip()
        if block.lang == "console":
            if not line.startswith("$ "):
                continue  # output
            line = line[2:]
        line = line.split("  #")[0].strip() if "  #" in line else line
        if not line or line.startswith("#"):
            continue
        argv = shlex.split(line, comments=True)
        assert argv[0] == "motive", f"{block.id}: {line!r} is not a motive command; mark the block (readme-test: skip REASON)"
        out.append(argv[1:])
    return out


def test_the_readme_has_examples():
    kinds = {b.lang for b in blocks()}
    assert "python" in kinds and "sh" in kinds


def test_the_docs_pages_have_examples():
    """The pages are read too: their examples are collected, of both kinds, with the page's name."""
    docs = [b for b in all_blocks() if b.file.startswith("docs/")]
    assert {b.lang for b in docs} >= {"python", "sh"}
    assert {"docs/capture.md", "docs/classes.md"} <= {b.file for b in docs}


@pytest.fixture(scope="module")
def shared_state(tmp_path_factory):
    """Per file: one namespace for its Python blocks and one folder (and data folder) for its shell lines, in order."""
    states: dict[str, dict] = {}

    def state(file: str) -> dict:
        if file not in states:
            stem = re.sub(r"\W", "-", file)
            states[file] = {"ns": {"__name__": "readme"}, "cwd": tmp_path_factory.mktemp(f"{stem}-cwd"),
                            "data": tmp_path_factory.mktemp(f"{stem}-data")}
        return states[file]

    return state


@pytest.mark.parametrize("block", all_blocks(), ids=lambda b: b.id)
def test_readme_example(block, shared_state, monkeypatch, capsys):
    state = shared_state(block.file)
    monkeypatch.setenv("XDG_DATA_HOME", str(state["data"]))
    monkeypatch.chdir(state["cwd"])
    _check_mark(block)
    if block.lang == "python":
        code = compile(block.body, block.id, "exec")
        exec(code, state["ns"])  # noqa: S102 - the documentation's own examples
        return
    for argv in _commands(block):
        if "-o" in argv:  # write where the example says, inside the temporary folder
            Path(argv[argv.index("-o") + 1]).parent.mkdir(parents=True, exist_ok=True)
        rc = main(argv)
        captured = capsys.readouterr()
        assert rc == 0, f"{block.id}: motive {shlex.join(argv)} exited {rc}:\n{captured.err}"
