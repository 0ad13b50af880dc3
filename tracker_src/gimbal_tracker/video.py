"""Writing the camera view to a video file.

MPEG-4 Part 2 (``mp4v``) through ``cv2.VideoWriter`` at the camera's 50 Hz.
OpenCV builds without a usable encoder open no writer; then the frames go to
an animated GIF (Pillow) next to the requested path, ``.gif`` in place of
the suffix. The GIF is the fallback only: its frames are kept in memory
until :meth:`VideoWriter.close` (palette images, halved in size by default,
about 0.2 MB per frame), and GIF delays are whole hundredths of a second.
"""
from pathlib import Path

import cv2
import numpy as np

from gimbal_common.errors import GimbalCosimError, ModelStateError, ParameterError


class VideoWriteError(GimbalCosimError, OSError):
    """A video file could not be opened or written (the message names the path)."""


class VideoWriter:
    """Frame-by-frame video writer with a GIF fallback.

    Parameters
    ----------
    path : str or Path
        Requested file, normally ``something.mp4``; its directory must exist.
    fps : float
        Frame rate (Hz); the thesis's camera runs at 50.
    backend : {"auto", "mp4v", "gif"}
        ``"auto"`` tries ``mp4v`` and falls back to GIF; the others force one
        (``"mp4v"`` raises :class:`VideoWriteError` if no encoder opens).
    gif_scale : float
        Size factor of the GIF frames (0 < scale <= 1).

    Notes
    -----
    The writer opens at the first frame, whose size fixes the video's.
    Frames are ``uint8`` monochrome ``(H, W)`` or BGR ``(H, W, 3)``. Use it
    as a context manager, or call :meth:`close` (idempotent), which returns
    the path actually written, also available as :attr:`written`.
    """

    def __init__(self, path, fps=50.0, *, backend="auto", gif_scale=0.5):
        self.path = Path(path)
        problems = []
        if not (isinstance(fps, (int, float)) and not isinstance(fps, bool) and 0 < fps <= 1000):
            problems.append(("fps", f"must be a frame rate in (0, 1000] Hz, got {fps!r}"))
        if backend not in ("auto", "mp4v", "gif"):
            problems.append(("backend", f"must be 'auto', 'mp4v' or 'gif', got {backend!r}"))
        if not (isinstance(gif_scale, (int, float)) and not isinstance(gif_scale, bool) and 0 < gif_scale <= 1):
            problems.append(("gif_scale", f"must lie in (0, 1], got {gif_scale!r}"))
        if problems:
            raise ParameterError(problems, where=f"VideoWriter({self.path})")
        if not self.path.parent.is_dir():
            raise VideoWriteError(f"{self.path}: directory {self.path.parent} does not exist")
        self.fps = float(fps)
        self.requested_backend = backend
        self.gif_scale = float(gif_scale)
        self.backend = None          # "mp4v" or "gif" once opened
        self.written = None          # Path of the file being written
        self.frames = 0
        self._size = None
        self._cv = None
        self._gif = []
        self._closed = False

    # ------------------------------------------------------------- opening
    def _open(self, w, h):
        if self.requested_backend in ("auto", "mp4v"):
            writer = cv2.VideoWriter(str(self.path), cv2.VideoWriter_fourcc(*"mp4v"), self.fps, (w, h), True)
            if writer.isOpened():
                self._cv, self.backend, self.written = writer, "mp4v", self.path
                return
            writer.release()
            if self.requested_backend == "mp4v":
                raise VideoWriteError(f"{self.path}: OpenCV could not open an mp4v encoder")
        self.backend, self.written = "gif", self.path.with_suffix(".gif")

    def _bgr(self, frame):
        if not isinstance(frame, np.ndarray) or frame.dtype != np.uint8 or not (
                frame.ndim == 2 or (frame.ndim == 3 and frame.shape[2] == 3)):
            raise ParameterError([("frame", "must be a uint8 (H, W) or (H, W, 3) array")],
                                 where=f"VideoWriter({self.path})")
        h, w = frame.shape[:2]
        if self._size is None:
            self._size = (w, h)
            self._open(w, h)
        elif self._size != (w, h):
            raise ParameterError([("frame", f"is {w} x {h} px, the video is {self._size[0]} x {self._size[1]}")],
                                 where=f"VideoWriter({self.path})")
        return cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR) if frame.ndim == 2 else frame

    # ------------------------------------------------------------- writing
    def write(self, frame):
        """Append one frame."""
        if self._closed:
            raise ModelStateError(f"VideoWriter({self.path}): write after close")
        bgr = self._bgr(frame)
        if self.backend == "mp4v":
            self._cv.write(bgr)
        else:
            from PIL import Image
            if self.gif_scale != 1.0:
                w, h = self._size
                size = (max(1, round(w * self.gif_scale)), max(1, round(h * self.gif_scale)))
                bgr = cv2.resize(bgr, size, interpolation=cv2.INTER_AREA)
            rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
            self._gif.append(Image.fromarray(rgb).quantize(colors=256, method=Image.Quantize.FASTOCTREE))
        self.frames += 1

    def close(self):
        """Finish the file; returns its path (``None`` if no frame was written). Idempotent."""
        if self._closed:
            return self.written
        self._closed = True
        if self._cv is not None:
            self._cv.release()
            self._cv = None
            if not self.written.is_file() or self.written.stat().st_size == 0:
                raise VideoWriteError(f"{self.written}: the encoder wrote no data")
        elif self._gif:
            frames, self._gif = self._gif, []
            delay_ms = 10 * max(1, round(100.0 / self.fps))
            try:
                frames[0].save(self.written, save_all=True, append_images=frames[1:],
                               duration=delay_ms, loop=0, optimize=False)
            except (OSError, ValueError) as exc:
                raise VideoWriteError(f"{self.written}: {exc}") from exc
        return self.written

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
