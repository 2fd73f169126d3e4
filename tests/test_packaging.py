"""motive as an installed package: the wheel carries the library and grammars and works from any folder.

``test_wheel_installs_and_runs_anywhere`` builds the wheel from a copy of the
sources, installs it into a new virtual environment under a temporary folder
and runs the core job from another temporary folder with nothing of the
checkout on the path. The wheel is installed without its dependencies into an
environment that sees this interpreter's site-packages after its own (plain
path lines in a ``.pth`` file: the editable install of the checkout there is
not activated), which keeps the test well under a minute on a loaded machine;
``test_every_import_is_declared`` checks instead that every third-party module
motive imports is a declared dependency. With ``MOTIVE_WHEEL_FRESH=1`` the
dependencies are installed from the package index into the new environment
instead (and open3d, too large for that, is then still taken from this
interpreter for ``motive render``).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import warnings
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))


def test_package_list_matches_the_tree():
    """Every package under motive/ is listed in pyproject.toml (it cannot use automatic discovery), and no more."""
    listed = set(PYPROJECT["tool"]["setuptools"]["packages"])
    mapped = set(PYPROJECT["tool"]["setuptools"]["package-dir"])
    found = {".".join(p.parent.relative_to(REPO).parts) for p in (REPO / "motive").rglob("__init__.py")}
    assert mapped == {"motive._library", "motive._grammars"}
    assert listed - mapped == found, f"add to / remove from [tool.setuptools] packages: {sorted(found ^ (listed - mapped))}"


def test_dependencies_declared():
    deps = " ".join(PYPROJECT["project"]["dependencies"])
    for name in ("numpy", "scipy", "SQLAlchemy", "nltk", "tqdm", "tomlkit", "platformdirs"):
        assert name in deps
    assert "matplotlib" not in deps
    assert any("matplotlib" in d for d in PYPROJECT["project"]["optional-dependencies"]["plot"])
    assert PYPROJECT["project"]["license"] == "MIT"  # an SPDX expression, not a table


#: Import names whose distribution is named otherwise, for modules not installed here.
_DISTRIBUTION = {"PIL": "pillow", "open3d": "open3d-cpu", "sqlalchemy": "SQLAlchemy", "imageio": "imageio"}


def _declared(requirements) -> set[str]:
    import re

    return {re.split(r"[<>=!~;\[ ]", r, maxsplit=1)[0].strip().lower().replace("_", "-") for r in requirements}


def _imports(path: Path, module_level: bool) -> set[str]:
    """Third-party top-level names imported by ``path``: at module level only, or anywhere (lazy imports too)."""
    import ast

    tree = ast.parse(path.read_text(encoding="utf-8"))
    out = set()
    for node in (tree.body if module_level else ast.walk(tree)):
        if isinstance(node, ast.Import):
            out |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module.split(".")[0])
    return out - set(sys.stdlib_module_names) - {"motive", "__future__"}


def test_every_import_is_declared():
    """Every third-party import is declared; outside motive/view/, a module-level one is a core dependency.

    An extra (the viewer, psycopg, Dask) may be imported lazily, inside the
    function that needs it, so that ``import motive`` works without it.
    """
    import importlib.metadata as md

    by_module = md.packages_distributions()
    core = _declared(PYPROJECT["project"]["dependencies"])
    extras = _declared(r for reqs in PYPROJECT["project"]["optional-dependencies"].values() for r in reqs)

    def dists(module: str) -> set[str]:
        return {d.lower().replace("_", "-") for d in by_module.get(module, [_DISTRIBUTION.get(module, module)])}

    for f in sorted((REPO / "motive").rglob("*.py")):
        viewer = (REPO / "motive" / "view") in f.parents
        for module in _imports(f, module_level=False):
            assert dists(module) & (core | extras), \
                f"{f.relative_to(REPO)} imports {module}, which pyproject.toml does not declare"
        if not viewer:
            for module in _imports(f, module_level=True):
                assert dists(module) & core, \
                    f"{f.relative_to(REPO)} imports {module} at module level, which is not a core dependency"


def test_resources_point_at_the_checkout_from_a_checkout():
    from motive import resources

    assert resources.checkout_root() == REPO
    assert resources.LIBRARY_DIR == REPO / "library"
    assert resources.GRAMMAR_DIR == REPO / "grammars"
    assert (resources.GRAMMAR_DIR / "detectors.toml").is_file() and (resources.GRAMMAR_DIR / "events.pcfg").is_file()
    with pytest.raises(ValueError, match="no shipped folder 'data'"):
        resources.shipped_dir("data")


def _run(cmd: list[str], cwd: Path, env: dict[str, str], timeout: float = 180) -> subprocess.CompletedProcess:
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, f"{' '.join(map(str, cmd))} exited {proc.returncode}:\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}"
    return proc


def _copy_sources(dest: Path) -> Path:
    """What the wheel is built from, without the checkout's build or cache folders."""
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", "build")
    for name in ("motive", "library", "grammars"):
        shutil.copytree(REPO / name, dest / name, ignore=ignore)
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(REPO / name, dest / name)
    return dest


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(venv python, venv bin, clean environment, how it was installed) for an installed wheel."""
    tmp = tmp_path_factory.mktemp("wheel")
    src = _copy_sources(tmp / "src")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "MOTIVE_DB", "VIRTUAL_ENV", "PYTHONHOME")}
    pip = [sys.executable, "-m", "pip"]
    _run([*pip, "wheel", "--no-deps", "--quiet", "-w", str(tmp / "dist"), str(src)], tmp, env, timeout=300)
    (wheel,) = (tmp / "dist").glob("motive-*.whl")
    with zipfile.ZipFile(wheel) as zf:
        names = set(zf.namelist())
    shipped = [f"motive/_{'grammars' if d == 'grammars' else 'library'}/{p.relative_to(REPO / d).as_posix()}"
               for d in ("library", "grammars") for p in sorted((REPO / d).rglob("*"))
               if p.is_file() and not p.name.startswith(".") and not p.name.endswith("~")]
    for name in [*shipped, "motive/resources.py"]:
        assert name in names, f"{wheel.name} lacks {name} (add its pattern to [tool.setuptools.package-data])"
    venv = tmp / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", str(venv)], tmp, env)
    vpy = venv / "bin" / "python"
    site = Path(subprocess.run([str(vpy), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                               capture_output=True, text=True, check=True).stdout.strip())
    if os.environ.get("MOTIVE_WHEEL_FRESH") == "1":
        _run([*pip, "--python", str(vpy), "install", "--quiet", "--prefer-binary", str(wheel)], tmp, env, timeout=900)
        how = "fresh"
    else:
        _share_site_packages(site)
        _run([*pip, "--python", str(vpy), "install", "--quiet", "--no-deps", "--ignore-installed", str(wheel)], tmp, env)
        how = "shared"
    env["XDG_DATA_HOME"] = str(tmp / "data")
    return vpy, venv / "bin", env, how, site


def _share_site_packages(site: Path) -> None:
    """Let the venv see this interpreter's site-packages after its own (plain paths: their .pth files are not run)."""
    own = {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}
    (site / "_motive_test_shared.pth").write_text("\n".join(sorted(own)) + "\n", encoding="utf-8")


def test_wheel_installs_and_runs_anywhere(installed, tmp_path):
    vpy, bin_, env, how, site = installed
    work = tmp_path / "elsewhere"
    work.mkdir()
    motive = [str(bin_ / "motive")]
    # the installed copy is the one imported, and it reads its shipped data from site-packages
    where = _run([str(vpy), "-c", "import motive, motive.resources as r; print(motive.__file__); print(r.LIBRARY_DIR); "
                                  "print(r.GRAMMAR_DIR); print(r.checkout_root())"], work, env).stdout.split("\n")
    assert Path(where[0]).is_relative_to(bin_.parent), where
    assert Path(where[1]).is_relative_to(site) and Path(where[1], "classes.toml").is_file(), where
    assert Path(where[2]).is_relative_to(site) and Path(where[2], "detectors.toml").is_file(), where
    assert where[3] == "None"

    out = _run([*motive, "db", "init", "--json"], work, env).stdout
    assert json.loads(out)["db"].startswith(env["XDG_DATA_HOME"])
    loaded = json.loads(_run([*motive, "db", "load", "--shipped", "--json"], work, env).stdout)
    assert loaded["added"] > 20 and not loaded.get("replaced")
    result = json.loads(_run([*motive, "classify", "salute", "--json"], work, env).stdout)
    assert result["input"] == "salute"
    assert "salute" in [m["class"] for m in result["matches"]]

    help_ = _run([*motive, "learn", "--help"], work, env).stdout
    if "--dry-run" in help_:
        _run([*motive, "learn", "--dry-run"], work, env)
    else:  # the option comes with the recogniser's rework of `motive learn`
        warnings.warn("motive learn --dry-run is not on this branch yet; its step was skipped")

    try:
        from motive.view._o3d import open3d

        open3d()
    except Exception as exc:  # noqa: BLE001 - ViewUnavailable or a broken open3d
        pytest.skip(f"open3d cannot be imported here ({exc}): motive render was not tried")
    if how == "fresh":  # open3d from this interpreter, after the environment's own packages
        _share_site_packages(site)
    png = work / "x.png"
    _run([*motive, "render", "salute", "-o", "x.png"], work, env)
    assert png.stat().st_size > 1000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in work.iterdir()) == ["x.png"]  # nothing else written where it ran
