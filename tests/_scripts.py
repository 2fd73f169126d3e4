"""Loading a script of ``scripts/`` as a module, for the tests of the evaluation and fuzzing scripts."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


def load_script(name: str, module_name: str | None = None) -> ModuleType:
    """``scripts/<name>.py`` imported as ``module_name`` (default ``name``), registered in ``sys.modules``.

    Registered so that worker processes and pickled references find its
    functions by module name.
    """
    spec = importlib.util.spec_from_file_location(module_name or name, SCRIPTS / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod
