"""Start a virtual X server (Xvfb) for tests and benchmarks of the real window.

Needs the ``xvfb`` package (``apt-get install -y xvfb xauth``).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import time
from contextlib import contextmanager
from typing import Iterator

__all__ = ["have_xvfb", "virtual_display"]


def have_xvfb() -> bool:
    """True when the ``Xvfb`` program is on ``PATH``."""
    return shutil.which("Xvfb") is not None


@contextmanager
def virtual_display(size: tuple[int, int] = (1280, 1024), timeout: float = 10.0) -> Iterator[str]:
    """Run Xvfb for the duration of a ``with`` block and yield its ``DISPLAY`` (e.g. ``":3"``).

    The server picks a free display number itself (``-displayfd``); it is
    terminated (then killed) on exit. ``DISPLAY`` in ``os.environ`` is not changed.

    Raises
    ------
    RuntimeError
        When Xvfb is missing or does not start within ``timeout`` seconds.
    """
    exe = shutil.which("Xvfb")
    if exe is None:
        raise RuntimeError("Xvfb is not installed (apt-get install -y xvfb xauth)")
    r, w = os.pipe()
    proc = subprocess.Popen(
        [exe, "-displayfd", str(w), "-screen", "0", f"{size[0]}x{size[1]}x24", "-nolisten", "tcp", "-noreset"],
        pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    os.close(w)
    try:
        deadline = time.monotonic() + timeout
        buf = b""
        os.set_blocking(r, False)
        while b"\n" not in buf:
            if proc.poll() is not None:
                raise RuntimeError(f"Xvfb exited with status {proc.returncode} before it was ready")
            if time.monotonic() > deadline:
                raise RuntimeError(f"Xvfb did not start within {timeout} s")
            try:
                chunk = os.read(r, 64)
                if chunk:
                    buf += chunk
                    continue
            except BlockingIOError:
                pass
            time.sleep(0.02)
        yield f":{int(buf.split()[0])}"
    finally:
        os.close(r)
        if proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(5.0)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(5.0)
