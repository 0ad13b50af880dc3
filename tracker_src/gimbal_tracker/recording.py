"""The tracker's inspection video: each processed frame with the thesis's overlays.

Adapts :func:`.overlay.draw_overlay` and :class:`.video.VideoWriter` to the
``frame_sink(frame, info)`` hook of :class:`.model.TrackerModel`: the view
centre (red point in an 80 x 80 px black square), the 60 x 60 px green track
gate where the detector looked (or, in a whole-frame search, around the
detection), the time and the track state.
"""
import numpy as np

from .overlay import draw_overlay
from .video import VideoWriter

STATE_NAMES = ("ACQUIRING", "TRACKING", "LOST")


class FrameRecorder:
    """Writes every ``every``-th frame, annotated, to ``path`` (.mp4, or .gif as fallback).

    Parameters
    ----------
    path : str or Path
        Video file; its directory must exist.
    camera : Camera
        Gives the frame size.
    every : int
        Keep one frame in ``every`` (the video's rate is 50 / every Hz).
    fps : float
        Camera frame rate (Hz).
    """

    def __init__(self, path, camera, every=1, fps=50.0):
        self.every = int(every)
        self.writer = VideoWriter(path, fps=fps / self.every,
                                  backend="gif" if str(path).lower().endswith(".gif") else "auto")
        self._buf = np.empty(camera.shape + (3,), dtype=np.uint8)
        self._n = 0

    def add(self, frame, info):
        """The ``frame_sink`` hook: annotate and write (every ``every``-th call)."""
        n, self._n = self._n, self._n + 1
        if n % self.every:
            return
        det = info["detection"]
        gate = info["gate"]
        if gate is None and det.found:
            gate = (det.u, det.v)
        text = [f"t = {info['t']:.2f} s", STATE_NAMES[info["state"]] + (" *" if det.found else "")]
        self.writer.write(draw_overlay(frame, gate, info["gate_size"], text, out=self._buf))

    def close(self):
        """Finish the file; returns the path written (None without frames)."""
        return self.writer.close()
