"""The documentation site (issue 22): it builds strictly, links nothing outside
the repository, dates figures by version, and its limits table is the code's.

The examples of the pages run in tests/test_readme.py, with the README's.
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import inspect
import operator
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
DOCS = REPO / "docs"
README = REPO / "README.md"
PAGES = sorted(DOCS.glob("*.md"))
#: Every Markdown file a user reads: the README, the pages, and the library
#: format (included into docs/library-format.md).
TEXTS = [README, *PAGES, REPO / "library" / "README.md"]

#: The README's length, in lines, that issue 22 allows.
README_MAX_LINES = 300

_LINK = re.compile(r"\]\(([^)\s]+)\)|\bsrc=\"([^\"]+)\"")
_FENCED = re.compile(r"```.*?```", re.DOTALL)
_SESSION = re.compile(r"\b(?:this|last|previous|next|that) session\b|\bsession \d|\bsession's\b|\bsessions'", re.IGNORECASE)


def _prose(path: Path) -> str:
    """The file's text without its fenced blocks (commands and output are not links)."""
    return _FENCED.sub("", path.read_text(encoding="utf-8"))


def _docs_extra_missing() -> str | None:
    for module in ("mkdocs", "material", "mkdocstrings", "mkdocstrings_handlers.python"):
        if importlib.util.find_spec(module) is None:
            return f"the docs extra is not installed ({module} missing): pip install -e '.[docs]'"
    return None


def test_issue22_site_builds_strict(tmp_path):
    """`mkdocs build --strict`: a broken link, a missing page or a missing API reference fails."""
    missing = _docs_extra_missing()
    if missing:
        pytest.skip(missing)
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1", "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    site = tmp_path / "site"
    run = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(REPO / "mkdocs.yml"), "-d", str(site)],
                         cwd=REPO, env=env, capture_output=True, text=True, timeout=600, check=False)
    assert run.returncode == 0, run.stdout + run.stderr
    for page in PAGES:
        out = site / ("index.html" if page.stem == "index" else f"{page.stem}/index.html")
        assert out.is_file(), f"{page.name} was not built"
    api = (site / "api" / "index.html").read_text(encoding="utf-8")
    for name in ("motive.kinematics.sample", "motive.movement.SuperMovement", "motive.store.library.Library"):
        assert f'id="{name}"' in api, f"the API reference lacks {name}"
    library_format = (site / "library-format" / "index.html").read_text(encoding="utf-8")
    assert "[movement.salute]" in library_format, "library/README.md was not included"


def test_issue22_every_page_is_in_the_nav():
    nav = set(re.findall(r":\s*([\w-]+\.md)\s*$", (REPO / "mkdocs.yml").read_text(encoding="utf-8"), re.MULTILINE))
    assert nav == {p.name for p in PAGES}


def test_issue22_readme_at_most_300_lines():
    lines = README.read_text(encoding="utf-8").count("\n")
    assert lines <= README_MAX_LINES, f"README.md has {lines} lines"


@pytest.mark.parametrize("path", TEXTS, ids=lambda p: p.relative_to(REPO).as_posix())
def test_issue22_no_link_outside_the_repository(path):
    """Every link and image resolves to a file of the repository; none leaves it (no ../shared, no thesis path)."""
    text = path.read_text(encoding="utf-8")
    assert "../shared" not in text and "thesis.txt" not in text and "DESIGN.md" not in text
    for m in _LINK.finditer(_prose(path)):
        target = (m[1] or m[2]).split("#")[0]
        assert not re.match(r"[a-z][a-z0-9+.-]*:", target, re.IGNORECASE), f"{path.name}: {target} is outside the repository"
        if not target:
            continue  # an anchor on the same page (mkdocs --strict checks those)
        resolved = (path.parent / target).resolve()
        assert resolved.is_relative_to(REPO), f"{path.name}: {target} leaves the repository"
        assert resolved.exists(), f"{path.name}: {target} does not exist"


@pytest.mark.parametrize("path", TEXTS, ids=lambda p: p.relative_to(REPO).as_posix())
def test_issue22_figures_dated_by_version_not_session(path):
    found = _SESSION.findall(path.read_text(encoding="utf-8"))
    assert not found, f"{path.name} dates something by session: {found}"


def test_issue22_figures_name_the_version():
    version = re.search(r'^version = "([^"]+)"', (REPO / "pyproject.toml").read_text(encoding="utf-8"), re.MULTILINE)[1]
    for page in ("evaluation.md", "performance.md", "store.md"):
        assert f"motive {version}" in (DOCS / page).read_text(encoding="utf-8"), f"{page} does not date its figures by version"


# -- the limits table --------------------------------------------------------

_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Pow: operator.pow,
        ast.LShift: operator.lshift, ast.Div: operator.truediv}


def _constant(node: ast.AST) -> float:
    """The value of a constant expression of numbers (``1 << 30``, ``2**23``), without evaluating code."""
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
        return node.value
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        return -_constant(node.operand)
    if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
        return _OPS[type(node.op)](_constant(node.left), _constant(node.right))
    raise ValueError(f"not a constant expression: {ast.dump(node)}")


def _script_constant(script: str, name: str) -> float:
    tree = ast.parse((REPO / script).read_text(encoding="utf-8"))
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == name for t in node.targets):
            return _constant(node.value)
    raise AssertionError(f"{script} defines no {name}")


def _limit_rows() -> list[tuple[str, str]]:
    text = (DOCS / "limits.md").read_text(encoding="utf-8")
    table = text[text.index("| constant | value |"):]
    rows = []
    for line in table.splitlines()[2:]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows.append((cells[0], cells[1].strip("`")))
    return rows


def _value_in_code(name: str) -> float:
    m = re.fullmatch(r"`([\w/.]+\.py): (\w+)`", name)
    if m:
        return _script_constant(m[1], m[2])
    m = re.fullmatch(r"`([\w.]+)\.(\w+)` \(its `(\w+)` argument\)", name)
    if m:
        return inspect.signature(getattr(importlib.import_module(m[1]), m[2])).parameters[m[3]].default
    m = re.fullmatch(r"`([\w.]+)\.(\w+)\.(\w+)` \(column length\)", name)
    if m:  # a store column's length, stated where the schema states it (``String(200)``)
        return getattr(importlib.import_module(m[1]), m[2]).__table__.c[m[3]].type.length
    m = re.fullmatch(r"`([\w.]+)\.([A-Z_]+)`", name)
    assert m, f"limits.md: cannot read the constant {name!r}"
    value = getattr(importlib.import_module(m[1]), m[2])
    return value.pattern if isinstance(value, re.Pattern) else value  # a character class: its pattern


def test_issue22_limits_table_has_rows():
    assert len(_limit_rows()) >= 10


@pytest.mark.parametrize("name,value", _limit_rows(), ids=[r[0].strip("`") for r in _limit_rows()])
def test_issue22_limits_table_states_the_codes_value(name, value):
    assert _value_in_code(name) == ast.literal_eval(value), f"limits.md says {name} = {value}"


def test_issue23_every_store_column_length_has_a_row():
    """Each length of a text column of the entry tables (what ``column_problems`` checks values against) is stated.

    ``motive_meta`` and ``clips`` are left out: motive alone writes their keys (a
    schema key, a SHA-256 digest, a task name), never a library file's text.
    """
    from sqlalchemy import String

    from motive.store import models

    internal = {models.MetaRow.__tablename__, models.ClipRow.__tablename__}
    lengths = {col.type.length for table in models.Base.metadata.tables.values() if table.name not in internal
               for col in table.columns if isinstance(col.type, String) and col.type.length is not None}
    stated = {int(_value_in_code(n)) for n, _ in _limit_rows() if n.endswith("(column length)")}
    assert lengths and lengths == stated, f"column lengths {sorted(lengths)}, limits.md states {sorted(stated)}"


def test_issue22_every_limit_named_on_the_page_has_a_row():
    """A constant the page's prose names (``motive.x.MAX_Y`` or a bare ``MAX_Y``) has its row in the table."""
    text = (DOCS / "limits.md").read_text(encoding="utf-8")
    prose = text[: text.index("| constant | value |")]
    named = set(re.findall(r"`(?:[\w.]+\.)?((?:MAX|MIN)_[A-Z_]+|VALUE_LIMIT)`", prose))
    in_table = {c for n, _ in _limit_rows() for c in re.findall(r"\b[A-Z][A-Z_]{2,}\b", n)}
    assert named and named <= in_table, f"named without a row: {sorted(named - in_table)}"


def test_issue22_mapping_file_format_documented():
    """The keys a mapping file may have (motive.mocap.presets) are in the capture page's table."""
    from motive.mocap import presets

    text = (DOCS / "capture.md").read_text(encoding="utf-8")
    section = text[text.index("### The mapping file"):]
    for key in ("name", "scale", "up", "[joints]"):
        assert f"`{key}`" in section, key
    assert "``[joints]``" in presets.__doc__ and "``scale``" in presets.__doc__  # what the page documents
