"""Where the shipped movement library and grammars are read from.

The checkout keeps them at the top level (``library/``, ``grammars/``); the
wheel ships the same folders as package data of ``motive._library`` and
``motive._grammars`` (``[tool.setuptools.package-dir]`` in ``pyproject.toml``)
and they are read back through :mod:`importlib.resources`, so motive finds
them once installed, from any folder.

When motive is imported from a checkout (the package sits beside
``pyproject.toml``, ``library/`` and ``grammars/``: an editable install, or
``PYTHONPATH`` pointing at the clone) the checkout's own folders are used, so
an edit there takes effect without reinstalling.

This is the one place that knows these locations: :data:`LIBRARY_DIR` and
:data:`GRAMMAR_DIR` are what every other module imports.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["LIBRARY_DIR", "GRAMMAR_DIR", "shipped_dir", "checkout_root", "user_data_dir", "learned_pcfg"]

#: Folder name in a checkout -> package that ships it in the wheel.
_PACKAGES = {"library": "motive._library", "grammars": "motive._grammars"}


def user_data_dir() -> Path:
    """The user's data folder for motive, where what motive writes by default lives (never the package).

    :func:`platformdirs.user_data_dir` for ``motive``: on Linux ``$XDG_DATA_HOME/motive`` (default
    ``~/.local/share/motive``); the same folder as the default library database
    (:func:`motive.store.default_url`). Not created here.
    """
    from platformdirs import user_data_dir as _user_data_dir  # noqa: PLC0415

    return Path(_user_data_dir("motive", appauthor=False))


def learned_pcfg() -> Path:
    """Where ``motive learn`` writes the learned rule probabilities by default and the recogniser reads them
    from when the file exists: ``events.pcfg`` in :func:`user_data_dir`."""
    return user_data_dir() / "events.pcfg"


def checkout_root() -> Path | None:
    """The clone motive is imported from, or ``None`` when it runs from an installed wheel.

    A folder counts as a checkout of motive when it holds ``pyproject.toml``
    and both ``library/`` and ``grammars/`` beside the ``motive`` package.
    """
    root = Path(__file__).resolve().parent.parent
    if (root / "pyproject.toml").is_file() and all((root / name).is_dir() for name in _PACKAGES):
        return root
    return None


def _packaged(package: str) -> Path:
    """The folder of the data package ``package`` as a real path on disk.

    The wheel is installed unpacked, so the resource container is a folder;
    a namespace package (no ``__init__.py``, as here) comes back from
    :func:`importlib.resources.files` as a ``MultiplexedPath`` over its
    folders, of which the first holds the files.
    """
    try:
        root = resources.files(package)
    except ModuleNotFoundError:
        raise FileNotFoundError(f"motive's shipped data package {package} is not installed; reinstall motive") from None
    if isinstance(root, Path):
        return root
    paths = getattr(root, "_paths", None)  # importlib.readers.MultiplexedPath
    if paths:
        return Path(paths[0])
    return Path(str(root))


def shipped_dir(name: str) -> Path:
    """The folder of shipped files ``name`` (``"library"`` or ``"grammars"``).

    Parameters
    ----------
    name : {"library", "grammars"}

    Returns
    -------
    Path
        The checkout's own folder when motive runs from a checkout, else the
        installed package data.
    """
    if name not in _PACKAGES:
        raise ValueError(f"no shipped folder {name!r}; there are {', '.join(_PACKAGES)}")
    root = checkout_root()
    if root is not None:
        return root / name
    return _packaged(_PACKAGES[name])


#: The shipped movement library (movements, poses, bodies and classes, TOML).
LIBRARY_DIR: Path = shipped_dir("library")
#: The shipped event grammar and detectors (``events.pcfg``, the learned probabilities of the classes' rules, and ``detectors.toml``).
GRAMMAR_DIR: Path = shipped_dir("grammars")
