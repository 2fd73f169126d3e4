"""Import open3d lazily, with a one-line message when it cannot be loaded.

Only :mod:`motive.view` imports open3d, and only through :func:`open3d`.
"""

from __future__ import annotations

import os
import tempfile
from types import ModuleType

__all__ = ["ViewUnavailable", "open3d", "have_display"]

_MODULE: ModuleType | None = None


class ViewUnavailable(RuntimeError):
    """open3d (or a library it needs) cannot be loaded; the message says how to fix it."""


def open3d() -> ModuleType:
    """The ``open3d`` module, imported on first use.

    Raises
    ------
    ViewUnavailable
        With one line naming the fix: the Debian package ``libusb-1.0-0`` when
        ``libusb-1.0.so.0`` is missing, the ``view`` extra when open3d itself
        is not installed.
    """
    global _MODULE
    if _MODULE is not None:
        return _MODULE
    _quiet_runtime_dir()
    try:
        import open3d as o3d  # noqa: PLC0415
    except ImportError as exc:
        msg = str(exc)
        if "libusb" in msg:
            raise ViewUnavailable(
                "open3d needs the system library libusb-1.0.so.0: "
                "apt-get install -y --no-install-recommends libusb-1.0-0"
            ) from None
        if getattr(exc, "name", None) == "open3d" or "No module named 'open3d'" in msg:
            raise ViewUnavailable("open3d is not installed: pip install 'motive[view]' (motive's view extra, with open3d-cpu)") from None
        raise ViewUnavailable(f"open3d cannot be imported: {msg.splitlines()[0] if msg else type(exc).__name__}") from None
    try:  # keep the console quiet: open3d logs every EGL fallback at Info
        o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    except Exception:  # pragma: no cover - very old open3d
        pass
    _MODULE = o3d
    return o3d


def _quiet_runtime_dir() -> None:
    """Give Mesa a private ``XDG_RUNTIME_DIR`` when none is set (else it prints an error per context)."""
    if os.environ.get("XDG_RUNTIME_DIR"):
        return
    path = os.path.join(tempfile.gettempdir(), f"motive-runtime-{os.getuid()}")
    try:
        os.makedirs(path, mode=0o700, exist_ok=True)
        if os.stat(path).st_uid == os.getuid():
            os.chmod(path, 0o700)
            os.environ["XDG_RUNTIME_DIR"] = path
    except OSError:  # pragma: no cover - only a warning is lost
        pass


def have_display() -> bool:
    """True when ``DISPLAY`` or ``WAYLAND_DISPLAY`` names a display.

    open3d 0.20 falls back to an invisible EGL buffer when there is none and
    a window would then run forever unseen, so interactive code checks first.
    """
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
