"""The movement library's text format (TOML): read, write, errors with file:line.

>>> from motive.notation import read_text, dumps
>>> doc = read_text('''
... [movement.nod]
... neck = [{angle = "20deg", axis = "-x", interp = "ease_in_out", duration = 0.5}]
... ''')
>>> doc.movements[0].movement.joints
('neck',)

The format is documented in ``library/README.md``; :mod:`.values` lists the
attribute syntax. Reading never evaluates anything: files are data.
"""

from .entries import KINDS, BodyEntry, Document, Entry, MovementClass, MovementEntry, PoseEntry, entry_from_dict
from .errors import NotationError, Problem
from .reader import FORMAT_VERSION, check_references, library_files, read_file, read_paths, read_text
from .writer import dumps, write_file, write_library

__all__ = [
    "KINDS", "BodyEntry", "Document", "Entry", "MovementClass", "MovementEntry", "PoseEntry", "entry_from_dict",
    "NotationError", "Problem",
    "FORMAT_VERSION", "check_references", "library_files", "read_file", "read_paths", "read_text",
    "dumps", "write_file", "write_library",
]
