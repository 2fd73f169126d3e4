"""Render clips to RGB arrays and image files without a display.

Uses open3d's legacy ``Visualizer`` with a hidden window; with no X server
open3d renders through EGL with Mesa on the CPU. Output is deterministic
(pixel-identical across runs).

Arrays are ``(H, W, 3)`` ``uint8``, row 0 at the top, in the pixel layout of
:meth:`motive.view.camera.Camera.project`.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np
from numpy.typing import NDArray

from .._progress import progress_bar
from ._o3d import open3d
from .camera import Camera, frame_points
from .scene import LABEL_CHAR_WIDTH, Clip, Scene

__all__ = [
    "BACKGROUND",
    "Renderer",
    "apply_camera",
    "default_camera",
    "fit_labels",
    "MIN_LABEL_PIXELS",
    "frame_count",
    "frame_times",
    "render_frames",
    "save_png",
    "save_strip",
    "save_gif",
    "save_mp4",
    "save",
    "image_size",
]

Image = NDArray[np.uint8]

#: Background colour, RGB in [0, 1] (a pale blue-grey, so black means "nothing rendered").
BACKGROUND = (0.93, 0.95, 0.98)


#: The least height in pixels of a line of label text (ascender to descender) that :func:`fit_labels` aims for:
#: at 14 pixels the small letters are about 7 pixels tall, the smallest that read at a glance.
MIN_LABEL_PIXELS = 14.0

#: :func:`fit_labels` does not wrap label lines shorter than this many characters.
MIN_LABEL_CHARS = 6

#: The tallest :func:`fit_labels` makes a label line, in body heights.
MAX_LABEL_CAP = 0.25


def default_camera(scene: Scene, width: int, height: int, at: float | None = None) -> Camera:
    """A camera that frames every pose of the scene's clips, and the floor under them.

    ``at``: frame only the poses at ``at`` seconds (a still centred on the
    bodies as they are then; see :meth:`Scene.framing_points`). A scene
    with labels whose meshes are not built yet first has them fitted to the
    image (:func:`fit_labels`).
    """
    if scene.labels and not scene.meshes_built:
        return fit_labels(scene, width, height, at=at)
    return frame_points(scene.framing_points(at), width, height, floor_y=scene.floor_height())


def fit_labels(scene: Scene, width: int, height: int, min_pixels: float = MIN_LABEL_PIXELS,
               at: float | None = None) -> Camera:
    """Size and wrap the scene's labels so every line is at least ``min_pixels`` tall in a ``width`` x ``height`` image.

    A label line may be no wider than the space between its body and the
    next (so labels never overlap), and the letters of all labels are one
    size. Seen whole, a row of four bodies at 640x480 leaves a label that
    fits that width a few pixels tall; so this measures the smallest line
    (the farthest from the camera) through the camera that frames the
    scene, makes the letters as tall as ``min_pixels`` needs (raising
    :attr:`Scene.label_cap`, to at most :data:`MAX_LABEL_CAP` body heights)
    and wraps the lines to fit the width (:attr:`Scene.label_chars`,
    :func:`~motive.view.scene.wrap_name`; not below
    :data:`MIN_LABEL_CHARS` characters), and frames again, until the
    lines are tall enough or can grow no more. Returns the camera that
    frames the scene so labelled.
    """
    if scene.meshes_built:
        raise ValueError("fit_labels: the scene's label meshes are already built")
    scene.label_chars, scene.label_cap = None, type(scene).label_cap
    body_h = max(c.body.height for c in scene.clips)
    camera = frame_points(scene.framing_points(at), width, height, floor_y=scene.floor_height())
    for _ in range(8):
        px = scene.label_pixels(camera)
        if px.size == 0 or float(px.min()) >= min_pixels - 1e-6:
            break
        need = min(1.02 * min_pixels * scene.label_height / float(px.min()), MAX_LABEL_CAP * body_h)  # metres
        chars = max(MIN_LABEL_CHARS, int(scene.label_width / (LABEL_CHAR_WIDTH * need)))
        longest = max(len(t) for text in scene.labels or [] for t in text.split(": "))
        setting = (None if chars >= longest else chars, max(scene.label_cap, need / body_h))
        if setting == (scene.label_chars, scene.label_cap):
            break  # as tall as they may be
        scene.label_chars, scene.label_cap = setting
        camera = frame_points(scene.framing_points(at), width, height, floor_y=scene.floor_height())
    return camera


def apply_camera(vis: Any, camera: Camera) -> None:
    """Set an open3d visualizer's view to ``camera`` exactly (call after ``add_geometry``)."""
    o3d = open3d()
    params = o3d.camera.PinholeCameraParameters()
    k = camera.intrinsic()
    params.intrinsic = o3d.camera.PinholeCameraIntrinsic(camera.width, camera.height, k[0, 0], k[1, 1], k[0, 2], k[1, 2])
    params.extrinsic = camera.extrinsic()
    ok = vis.get_view_control().convert_from_pinhole_camera_parameters(params, allow_arbitrary=True)
    if ok is False:  # pragma: no cover - open3d refuses only on size mismatch
        raise RuntimeError(f"open3d refused the camera for a {camera.width}x{camera.height} view")


def configure(vis: Any) -> None:
    """Background, lighting and back faces of a legacy visualizer."""
    opt = vis.get_render_option()
    opt.background_color = np.asarray(BACKGROUND)
    opt.light_on = True
    opt.mesh_show_back_face = True
    o3d = open3d()
    # open3d's binding names its SmoothShade value (1) "Color"; the default is
    # flat shading from triangle normals, which these meshes do not carry
    opt.mesh_shade_option = o3d.visualization.MeshShadeOption(1)


class Renderer:
    """Offscreen renderer of a :class:`~motive.view.scene.Scene`.

    Parameters
    ----------
    scene : Scene
    width, height : int
        Image size in pixels.
    camera : Camera, optional
        Default :func:`default_camera`.

    Use as a context manager, or call :meth:`close`.
    """

    def __init__(self, scene: Scene, width: int = 640, height: int = 480, camera: Camera | None = None):
        o3d = open3d()
        self.scene = scene
        self.camera = (camera or default_camera(scene, width, height)).resized(width, height)
        self.width, self.height = int(width), int(height)
        self._vis = o3d.visualization.Visualizer()
        if not self._vis.create_window(window_name="motive", width=self.width, height=self.height, visible=False):
            raise RuntimeError("open3d could not create an offscreen rendering context")
        configure(self._vis)
        for g in scene.geometries():
            self._vis.add_geometry(g)
        apply_camera(self._vis, self.camera)
        self._closed = False

    def render(self, t: float) -> Image:
        """The scene at time ``t`` seconds, ``(height, width, 3)`` uint8."""
        self.scene.set_time(t)
        for g in self.scene.moving_geometries():
            self._vis.update_geometry(g)
        buf = self._vis.capture_screen_float_buffer(do_render=True)
        img = np.asarray(buf)
        img *= 255.0
        img += 0.5
        np.clip(img, 0.0, 255.0, out=img)
        return img.astype(np.uint8)

    def frames(self, times: Iterable[float], *, progress: bool | None = None,
               each: Callable[[float], Any] | None = None) -> list[Image]:
        """One image per time (seconds), with a bar of frames on stderr (see :func:`motive._progress.progress_bar`).

        ``progress``: ``None`` shows the bar only when stderr is a terminal.
        ``each``: called after every frame with its time (e.g. to note the
        caption then on screen).
        """
        out = []
        for t in progress_bar(list(times), desc="render", unit="frame", progress=progress):
            out.append(self.render(float(t)))
            if each is not None:
                each(float(t))
        return out

    def close(self) -> None:
        """Destroy the hidden window and free the visualizer.

        The visualizer object is dropped here, not left to the garbage
        collector: open3d's destructor tears down the current GL context, and
        run later it would blank the next renderer's images.
        """
        if not self._closed:
            self._closed = True
            vis, self._vis = self._vis, None
            vis.destroy_window()
            del vis

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass


def frame_count(start: float, end: float, fps: float) -> float:
    """How many times :func:`frame_times` gives, without making them (``inf`` for an unbounded span)."""
    if not fps > 0:
        raise ValueError(f"fps must be > 0, got {fps}")
    span = (end - start) * fps  # a Python float: overflows to inf, never raises
    if not math.isfinite(span):
        return math.inf
    n = math.floor(span + 1e-9) + 1
    return float(n + (start + (n - 1) / fps < end - 1e-9))  # the very comparison frame_times makes


def frame_times(start: float, end: float, fps: float) -> NDArray[np.float64]:
    """Times from ``start`` to ``end`` (both included) at ``fps`` frames per second."""
    if not fps > 0:
        raise ValueError(f"fps must be > 0, got {fps}")
    n = int(np.floor((end - start) * fps + 1e-9)) + 1
    t = start + np.arange(n) / fps
    if t[-1] < end - 1e-9:
        t = np.append(t, end)
    return t


def render_frames(clips: Clip | Sequence[Clip], times: Iterable[float], width: int = 640, height: int = 480,
                  *, labels: Sequence[str] | None = None, camera: Camera | None = None,
                  captions: Sequence[tuple[float, float, str]] = (), progress: bool | None = None) -> list[Image]:
    """Render one or more clips (side by side) at ``times`` seconds.

    ``captions``: ``(start, end, text)`` shown on the floor within each span
    (see :class:`~motive.view.scene.Scene`). ``progress``: a bar of frames
    on stderr (``None``: when stderr is a terminal).
    """
    cl = [clips] if isinstance(clips, Clip) else list(clips)
    with Renderer(Scene(cl, labels=labels, captions=captions), width, height, camera) as r:
        return r.frames(times, progress=progress)


def _pil():
    try:
        from PIL import Image as PILImage  # noqa: PLC0415
    except ImportError:  # pragma: no cover
        raise RuntimeError("writing images needs Pillow: pip install 'motive[view]' (or pip install pillow)") from None
    return PILImage


def _parent(path: str | os.PathLike[str]) -> Path:
    p = Path(path)
    if p.parent and not p.parent.exists():
        raise FileNotFoundError(f"{p}: directory {p.parent} does not exist")
    return p


def save_png(image: Image, path: str | os.PathLike[str]) -> Path:
    """Write one ``(H, W, 3)`` uint8 image as PNG."""
    p = _parent(path)
    _pil().fromarray(np.ascontiguousarray(image)).save(p, format="PNG", optimize=True)
    return p


def save_strip(images: Sequence[Image], path: str | os.PathLike[str], gap: int = 4) -> Path:
    """Write images left to right (a strip of frames) as one PNG, ``gap`` pixels apart."""
    if not images:
        raise ValueError("save_strip: no images")
    h, w = images[0].shape[:2]
    bg = np.asarray(np.asarray(BACKGROUND) * 255, dtype=np.uint8) // 2
    out = np.empty((h, len(images) * w + (len(images) - 1) * gap, 3), dtype=np.uint8)
    out[:] = bg
    for k, im in enumerate(images):
        out[:, k * (w + gap): k * (w + gap) + w] = im
    return save_png(out, path)


def save_gif(images: Sequence[Image], path: str | os.PathLike[str], fps: float, *, progress: bool | None = None) -> Path:
    """Write an animated, looping GIF (Pillow) at ``fps`` frames per second, one GIF frame per image.

    ``progress``: a bar of the frames as they are encoded, on stderr (``None``: when stderr is a terminal).

    Frames share one adaptive palette so the file stays small. Pillow merges a
    frame identical to the one before into it (a longer duration); to keep
    exactly ``len(images)`` frames, such a frame gets its top left pixel
    from a spare palette entry of the same colour (no visible change).
    """
    if not images:
        raise ValueError("save_gif: no images")
    PILImage = _pil()
    p = _parent(path)
    # one palette for every frame, taken from a mosaic of a few frames; keep entry 255 spare
    pick = images[:: max(1, len(images) // 6)]
    mosaic = PILImage.fromarray(np.vstack(pick))
    pal_img = mosaic.quantize(colors=63, method=PILImage.Quantize.MEDIANCUT)
    palette = (pal_img.getpalette() or [])[: 63 * 3]
    palette += [0] * (63 * 3 - len(palette))
    indexed = [np.asarray(PILImage.fromarray(im).quantize(palette=pal_img, dither=PILImage.Dither.NONE))
               for im in progress_bar(images, desc="encode", unit="frame", progress=progress)]
    corner = int(indexed[0][0, 0])
    spare = 63
    palette = palette + palette[3 * corner: 3 * corner + 3]
    out = []
    prev: np.ndarray | None = None
    for a in indexed:
        a = a.copy()
        if prev is not None and np.array_equal(a, prev) and a[0, 0] in (corner, spare):
            a[0, 0] = spare if prev[0, 0] == corner else corner
        prev = a
        f = PILImage.fromarray(a, mode="P")
        f.putpalette(palette)
        out.append(f)
    duration = max(20, int(round(1000.0 / fps)))
    out[0].save(p, format="GIF", save_all=True, append_images=out[1:], duration=duration, loop=0,
                optimize=False, disposal=1)
    return p


def save_mp4(images: Sequence[Image], path: str | os.PathLike[str], fps: float, *, progress: bool | None = None) -> Path:
    """Write an H.264 MP4 (imageio + imageio-ffmpeg). Sizes are padded to even numbers.

    ``progress``: a bar of the frames as they are encoded, on stderr (``None``: when stderr is a terminal).
    """
    if not images:
        raise ValueError("save_mp4: no images")
    try:
        import imageio.v2 as imageio  # noqa: PLC0415
    except ImportError:  # pragma: no cover
        raise RuntimeError("writing MP4 needs imageio and imageio-ffmpeg: pip install 'motive[view]' (or pip install imageio imageio-ffmpeg)") from None
    p = _parent(path)
    h, w = images[0].shape[:2]
    ph, pw = h + h % 2, w + w % 2
    with imageio.get_writer(p, format="FFMPEG", fps=fps, codec="libx264", pixelformat="yuv420p",
                            macro_block_size=1, quality=7) as writer:
        for im in progress_bar(images, desc="encode", unit="frame", progress=progress):
            if (ph, pw) != (h, w):
                im = np.pad(im, ((0, ph - h), (0, pw - w), (0, 0)), mode="edge")
            writer.append_data(im)
    return p


def image_size(path: str | os.PathLike[str]) -> tuple[int, int]:
    """Width and height in pixels of an image or video file as written (PNG, GIF: Pillow; MP4: its first frame)."""
    p = Path(path)
    if p.suffix.lower() == ".mp4":
        import imageio.v2 as imageio  # noqa: PLC0415

        with imageio.get_reader(p, format="FFMPEG") as reader:
            w, h = reader.get_meta_data()["size"]
        return int(w), int(h)
    with _pil().open(p) as im:
        return int(im.width), int(im.height)


def save(images: Sequence[Image], path: str | os.PathLike[str], fps: float = 12.0, *, progress: bool | None = None) -> Path:
    """Write by extension: ``.png`` (one image, or a strip of several), ``.gif``, ``.mp4``.

    ``progress``: a bar of an animation's frames as they are encoded (``None``: when stderr is a terminal).
    """
    ext = Path(path).suffix.lower()
    if ext == ".png":
        return save_png(images[0], path) if len(images) == 1 else save_strip(images, path)
    if ext == ".gif":
        return save_gif(images, path, fps, progress=progress)
    if ext == ".mp4":
        return save_mp4(images, path, fps, progress=progress)
    raise ValueError(f"{path}: unknown image type {ext or '(none)'}; use .png, .gif or .mp4")
