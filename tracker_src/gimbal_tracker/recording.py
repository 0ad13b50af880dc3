"""The tracker's inspection video: each processed frame with the thesis's overlays.

Adapts :func:`.overlay.draw_overlay` and :class:`.video.VideoWriter` to the
``frame_sink(frame, info)`` hook of :class:`.model.TrackerModel`: the view
centre (red point in an 80 x 80 px black square), the 60 x 60 px green track
gate where the detector looked (or, in a whole-frame search, around the
detection), the time and the track state.
"""
import queue
import threading

import numpy as np

from .model import TRACK_STATES
from .overlay import draw_overlay
from .video import VideoWriter

#: The track state as the video shows it (upper case), by value.
STATE_NAMES = tuple(name.upper() for name in TRACK_STATES)


class FrameRecorder:
    """Writes every ``every``-th frame, annotated, to ``path`` (.mp4, or .gif as fallback).

    The overlays and the encoding run on a thread of their own, fed through a
    queue of at most ``queue_frames`` frame copies: OpenCV's encoder releases
    the GIL, so the video is written on a free core while the tracker goes on
    (the tracker's frame buffer is reused, hence the copies). The frames, their
    order and so the file are the same as written inline. An error of the
    writer (a full disk, say) is raised by the next :meth:`add` or by
    :meth:`close`; frames after it are dropped.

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
    queue_frames : int
        Frames waiting for the writer at most; :meth:`add` blocks beyond.
    """

    def __init__(self, path, camera, every=1, fps=50.0, queue_frames=8):
        self.every = int(every)
        self.writer = VideoWriter(path, fps=fps / self.every,
                                  backend="gif" if str(path).lower().endswith(".gif") else "auto")
        self._buf = np.empty(camera.shape + (3,), dtype=np.uint8)
        self._n = 0
        self._error = None
        self._queue = queue.Queue(maxsize=queue_frames)
        self._thread = threading.Thread(target=self._work, name="tracker-video", daemon=True)
        self._thread.start()

    def add(self, frame, info):
        """The ``frame_sink`` hook: queue the frame for annotation and writing (every ``every``-th call)."""
        if self._error is not None:
            raise self._error
        n, self._n = self._n, self._n + 1
        if n % self.every:
            return
        det = info["detection"]
        gate = info["gate"]
        if gate is None and det.found:
            gate = (det.u, det.v)
        text = [f"t = {info['t']:.2f} s", STATE_NAMES[info["state"]] + (" *" if det.found else "")]
        self._queue.put((frame.copy(), gate, info["gate_size"], text))

    def _work(self):
        while True:
            item = self._queue.get()
            if item is None:
                return
            if self._error is None:
                frame, gate, gate_size, text = item
                try:
                    self.writer.write(draw_overlay(frame, gate, gate_size, text, out=self._buf))
                except Exception as exc:  # reported by add / close, in the caller's thread
                    self._error = exc

    def close(self):
        """Write what is queued and finish the file; returns the path written (None without frames)."""
        if self._thread.is_alive():
            self._queue.put(None)
            self._thread.join()
        if self._error is not None:
            raise self._error
        return self.writer.close()
