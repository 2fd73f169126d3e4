"""Issue 23, "beyond the fixes": limits not covered by a finding of their own, each just under and just over.

The table of every limit is ``docs/limits.md`` (``tests/test_docs.py`` checks
each row's value against the code); the findings' own limits are tested in
``tests/test_reliability_*.py``.
"""

from __future__ import annotations

import pytest

from motive.notation import NotationError, read_paths, read_text
from motive.notation import reader

SMALL = '[movement.m]\nright_elbow = [{angle = 1, axis = "x", interp = "linear", duration = 1}]\n'


def test_library_file_over_max_file_bytes_refused_before_reading(tmp_path):
    """A sparse file one byte over the real limit is refused by its size, naming the file and the remedy."""
    big = tmp_path / "big.toml"
    with open(big, "wb") as f:
        f.truncate(reader.MAX_FILE_BYTES + 1)
    with pytest.raises(NotationError) as ei:
        read_paths([big])
    (line,) = str(ei.value).splitlines()
    assert line.startswith(f"{big}: a library file of more than 67,108,864 bytes: at most 67,108,864") and "split it" in line


@pytest.mark.parametrize("how", ["file", "text"])
def test_library_file_just_under_max_file_bytes_read_just_over_refused(tmp_path, monkeypatch, how):
    size = len(SMALL.encode())
    monkeypatch.setattr(reader, "MAX_FILE_BYTES", size)
    path = tmp_path / "m.toml"
    path.write_text(SMALL)
    read = (lambda t: read_paths([path])) if how == "file" else (lambda t: read_text(t, "m.toml"))
    assert [e.name for e in read(SMALL).movements] == ["m"]
    more = SMALL + "#"
    path.write_text(more)
    said = f"more than {size:,}" if how == "file" else f"{size + 1:,}"  # a file is read only to one byte past
    with pytest.raises(NotationError, match=f"a library file of {said} bytes"):
        read(more)


def test_fuzz_finding_npy_header_cut_mid_tuple_is_a_keypoint_error(tmp_path):
    """scripts/fuzz.py --kind keypoints (seed 7): a .npy header whose shape tuple is cut off. numpy reads such
    a header with the tokenize module, whose TokenError escaped as a Python message naming no file."""
    import io

    import numpy as np

    from motive.mocap.keypoints import KeypointError, read_keypoints

    buf = io.BytesIO()
    np.save(buf, np.zeros((23, 20, 3)), allow_pickle=False)
    data = buf.getvalue()
    cut = data.index(b"20,") + 3
    f = tmp_path / "cut.npy"
    f.write_bytes(data[:cut] + b"X" * 60 + data[cut + 60:])
    with pytest.raises(KeypointError) as ei:
        read_keypoints(f)
    (line,) = str(ei.value).splitlines()
    assert line.startswith(f"{f}: not a .npy array")


def test_library_file_from_a_pipe_is_read_to_the_limit_only(tmp_path):
    """A named pipe reports size 0: the reader takes at most one byte past the limit, never the whole stream."""
    import os
    import threading

    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    size = reader.MAX_FILE_BYTES + (1 << 20)

    def feed() -> None:
        try:
            with open(fifo, "wb") as f:
                chunk = b"#" * (1 << 20)
                for _ in range(size >> 20):
                    f.write(chunk)
        except BrokenPipeError:  # the reader stopped at the limit and closed its end
            pass

    t = threading.Thread(target=feed, daemon=True)
    t.start()
    with pytest.raises(NotationError, match="a library file of more than 67,108,864 bytes"):
        read_paths([fifo])
    t.join(10)


def test_library_text_counted_in_utf8_bytes(monkeypatch):
    """read_text counts bytes as a file's read does: 10 two-byte characters are 20 bytes."""
    monkeypatch.setattr(reader, "MAX_FILE_BYTES", len(SMALL.encode()) + 19)
    read_text(SMALL + "#" + "é" * 9, "m.toml")
    with pytest.raises(NotationError, match="a library file of"):
        read_text(SMALL + "#" + "é" * 10, "m.toml")
