"""Target (aircraft) trajectory: a piecewise closed-form flight path in the earth frame.

Earth frame as everywhere in the project: x forward (north), y starboard,
z **down**, origin at the gimbal pivot. Positions in m, velocities in m/s,
time in s from the experiment's time origin (the same absolute time the base
motion uses).

Default: the thesis's Chapter 4 scene
-------------------------------------
The thesis places the plane in a vertical "picture plane" 5000 m in front of
the camera, starting at VRML (x right, y up, z towards the viewer)
``(-2000, 1500, 0)`` m with the camera at VRML ``(0, 0, 5000)``; in earth axes
that is ``(5000, -2000, -1500)`` m (x_e = 5000 - z_v, y_e = x_v, z_e = -y_v).
The thesis gives no speeds. The default velocity ``(0, 55, -2.5)`` m/s is a
light aircraft: a Cessna 172S (Pilot's Operating Handbook, Textron Aviation)
cruises between 45 % and 75 % power at roughly 100-124 KTAS, and 55 m/s is
107 kt; its maximum rate of climb at sea level is 730 ft/min (3.7 m/s), and
2.5 m/s (490 ft/min) is a gentle cruise climb. The plane flies to starboard
and climbs, staying in the picture plane (v_x = 0).

Flight path
-----------
``target_path`` is a list of segments separated by ``;`` (blank segments,
e.g. after a trailing ``;``, are ignored), executed in order from the start
state at t = 0:

``straight T``
    hold the velocity for T s (T >= 0).
``turn T RATE``
    constant-rate horizontal turn for T s (T >= 0) at RATE deg/s; positive is
    to starboard (clockwise seen from above, i.e. a positive rotation about
    the down axis). The horizontal velocity turns on an exact circular arc of
    radius ``v_h / omega`` about a fixed centre; the vertical speed is kept.
``to X Y Z``
    fly straight to the earth point (X, Y, Z) m at the current speed
    ``|v|`` (all three components), arriving there after
    ``distance / |v|`` s. The velocity turns towards the point
    **instantly** at the start of the segment (a corner in the path: the
    velocity jumps, the position stays continuous) and is kept after
    arrival. The speed must not be zero and the point must not be the
    current position (within :data:`WAYPOINT_TOLERANCE_M`).

After the last segment the target flies straight on; an empty path is
straight flight for ever. A path has at most :data:`MAX_SEGMENTS` non-blank
segments and its text at most :data:`MAX_PATH_LENGTH` bytes (UTF-8), ASCII
only (:func:`text_problems`): the native Environment keeps a compiled path in
fixed-size arrays and reads the text as bytes. Before t = 0 the target is on the straight line
through the start state (the path begins at t = 0).

Evaluation is closed-form per piece (no integration): the start time and
state of every piece are computed once (:func:`make_path`), and
:func:`target_state` finds the piece by bisection, so the value at a time does
not depend on how it was reached. The piece starting exactly at a waypoint
begins at the waypoint itself, so a waypoint is reached exactly.

Pure :mod:`math`: the Environment FMU bundles no NumPy.
"""
import bisect
import math
from dataclasses import dataclass

from gimbal_common.errors import ParameterError

#: Outputs of :func:`target_state`, in order (the Environment's target outputs).
QUANTITIES = ("target_x", "target_y", "target_z", "target_vx", "target_vy", "target_vz")

#: The thesis scene's start position, earth frame (m): VRML (-2000, 1500, 0).
DEFAULT_POSITION = (5000.0, -2000.0, -1500.0)

#: Default start velocity, earth frame (m/s): light-aircraft cruise with a gentle climb.
DEFAULT_VELOCITY = (0.0, 55.0, -2.5)

#: A ``to`` point closer than this to the current position is an error (m).
WAYPOINT_TOLERANCE_M = 1e-6

#: Segment kinds and the names of their numbers.
SEGMENT_ARGS = {"straight": ("T",), "turn": ("T", "RATE"), "to": ("X", "Y", "Z")}

#: The segment grammar as messages show it: "straight T, turn T RATE, to X Y Z".
GRAMMAR = ", ".join(" ".join((kind,) + names) for kind, names in SEGMENT_ARGS.items())

#: Most non-blank segments of a path (a compiled path has at most 2 pieces per segment and 2 more).
MAX_SEGMENTS = 64

#: Longest ``target_path`` text, in bytes of UTF-8 (as given, before stripping).
MAX_PATH_LENGTH = 8192


@dataclass(frozen=True)
class Segment:
    """One parsed segment of ``target_path``.

    Attributes
    ----------
    index : int
        1-based position in the ``;``-separated text (blank pieces counted).
    text : str
        The segment as written, stripped.
    kind : str
        ``"straight"``, ``"turn"`` or ``"to"``.
    args : tuple of float
        ``(T,)`` s; ``(T, RATE)`` s, deg/s; ``(X, Y, Z)`` m.
    """

    index: int
    text: str
    kind: str
    args: tuple


@dataclass(frozen=True)
class Piece:
    """A stretch of constant-rate horizontal turning (``omega = 0``: straight).

    Attributes
    ----------
    t0 : float
        Start time (s).
    p0, v0 : tuple of float
        Position (m) and velocity (m/s) at ``t0``, earth frame.
    omega : float
        Turn rate about the down axis (rad/s), positive to starboard.
    """

    t0: float
    p0: tuple
    v0: tuple
    omega: float = 0.0


@dataclass(frozen=True)
class TargetPath:
    """A compiled flight path: pieces in time order, the last one unbounded.

    Attributes
    ----------
    pieces : tuple of Piece
        ``pieces[0].t0 == 0``; times strictly increasing.
    starts : tuple of float
        ``pieces[k].t0``, for bisection.
    segments : tuple of Segment
        The parsed ``target_path`` the pieces come from.
    """

    pieces: tuple
    starts: tuple
    segments: tuple = ()


def _number(token):
    """``float(token)`` if it is a finite number, else None."""
    try:
        value = float(token)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def parse_path(text):
    """Split ``target_path`` into segments and check their syntax.

    Parameters
    ----------
    text : str
        ``"kind numbers; kind numbers; ..."`` (module docstring).

    Returns
    -------
    (tuple of Segment, list of str)
        The well-formed segments and one message per malformed one (unknown
        kind, wrong count of numbers, a token that is not a finite number, a
        negative duration), each naming the segment's index and text; first,
        one message when there are more than :data:`MAX_SEGMENTS` segments.
    """
    segments, problems = [], []
    count = sum(1 for raw in text.split(";") if raw.strip())
    if count > MAX_SEGMENTS:
        problems.append(f"{count} segments, at most {MAX_SEGMENTS} allowed")
    for index, raw in enumerate(text.split(";"), start=1):
        piece = raw.strip()
        if not piece:
            continue
        where = f"segment {index} {piece!r}"
        kind, *tokens = piece.split()
        kind = kind.lower()
        names = SEGMENT_ARGS.get(kind)
        if names is None:
            problems.append(f"{where}: unknown kind {kind!r} ({GRAMMAR})")
            continue
        if len(tokens) != len(names):
            problems.append(f"{where}: {kind} takes {len(names)} number(s) "
                            f"({' '.join(names)}), got {len(tokens)}")
            continue
        values = [_number(tok) for tok in tokens]
        bad = [f"{n} = {tok!r}" for n, tok, v in zip(names, tokens, values) if v is None]
        if bad:
            problems.append(f"{where}: not a finite number: {', '.join(bad)}")
            continue
        if kind in ("straight", "turn") and values[0] < 0.0:
            problems.append(f"{where}: duration T must be >= 0 s, got {values[0]!r}")
            continue
        segments.append(Segment(index, piece, kind, tuple(values)))
    return tuple(segments), problems


def _turn_integrals(omega, tau):
    """``(sin(w tau) / w, (1 - cos(w tau)) / w)`` without cancellation (s); w = 0 gives (tau, 0)."""
    if omega == 0.0:
        return tau, 0.0
    half = math.sin(0.5 * omega * tau)
    return math.sin(omega * tau) / omega, 2.0 * half * half / omega


def piece_state(piece, tau):
    """Position and velocity ``tau`` s after the start of ``piece``.

    Returns
    -------
    tuple of float
        ``(x, y, z, vx, vy, vz)``, m and m/s.
    """
    (x0, y0, z0), (vx0, vy0, vz0) = piece.p0, piece.v0
    if piece.omega == 0.0:
        return (x0 + vx0 * tau, y0 + vy0 * tau, z0 + vz0 * tau, vx0, vy0, vz0)
    s, one_minus_c = _turn_integrals(piece.omega, tau)
    c, sn = math.cos(piece.omega * tau), math.sin(piece.omega * tau)
    # v_h(tau) = Rz(omega tau) v_h0 (positive about the down axis: north -> east).
    return (x0 + s * vx0 - one_minus_c * vy0,
            y0 + one_minus_c * vx0 + s * vy0,
            z0 + vz0 * tau,
            c * vx0 - sn * vy0,
            sn * vx0 + c * vy0,
            vz0)


def compile_path(position, velocity, segments):
    """Pieces of the flight path from the start state and parsed segments.

    Parameters
    ----------
    position : sequence of 3 float
        Start position at t = 0, earth frame (m).
    velocity : sequence of 3 float
        Start velocity, earth frame (m/s).
    segments : sequence of Segment
        From :func:`parse_path`.

    Returns
    -------
    (TargetPath, list of str)
        The path and one message per ``to`` segment that cannot be flown
        (zero speed, point at the current position); such a segment is
        skipped so that the later ones are still checked.
    """
    problems = []
    pieces = [Piece(0.0, tuple(map(float, position)), tuple(map(float, velocity)))]
    t = 0.0

    def push(piece):
        # a piece starting when the last one does replaces it (zero length)
        if pieces[-1].t0 == piece.t0:
            pieces[-1] = piece
        else:
            pieces.append(piece)

    for seg in segments:
        last = pieces[-1]
        here = piece_state(last, t - last.t0)
        if seg.kind == "straight":
            if seg.args[0] > 0.0 and last.omega != 0.0:
                push(Piece(t, here[:3], here[3:]))
            t += seg.args[0]
        elif seg.kind == "turn":
            duration, rate_deg = seg.args
            if duration > 0.0:
                push(Piece(t, here[:3], here[3:], math.radians(rate_deg)))
                t += duration
        else:  # "to"
            where = f"segment {seg.index} {seg.text!r}"
            vx, vy, vz = here[3:]
            speed = math.sqrt(vx * vx + vy * vy + vz * vz)
            dx, dy, dz = delta = [w - p for w, p in zip(seg.args, here[:3])]
            distance = math.sqrt(dx * dx + dy * dy + dz * dz)
            if speed == 0.0:
                problems.append(f"{where}: the speed is 0 m/s at the start of this segment, "
                                f"so the point is never reached")
                continue
            if distance <= WAYPOINT_TOLERANCE_M:
                problems.append(f"{where}: the point is the current position "
                                f"({', '.join(f'{p:.6g}' for p in here[:3])}) m, no direction to fly")
                continue
            leg = tuple(speed * d / distance for d in delta)
            push(Piece(t, here[:3], leg))
            t += distance / speed
            # the next piece starts exactly at the point (module docstring)
            push(Piece(t, tuple(seg.args), leg))
    last = pieces[-1]
    if last.omega != 0.0:  # straight on after a final turn
        end = piece_state(last, t - last.t0)
        push(Piece(t, end[:3], end[3:]))
    return TargetPath(tuple(pieces), tuple(p.t0 for p in pieces), tuple(segments)), problems


def text_problems(text):
    """What makes the raw ``target_path`` ``text`` (before stripping) unreadable (list of str).

    Longer than :data:`MAX_PATH_LENGTH` bytes of UTF-8, or not ASCII (the
    segment grammar has only ASCII characters); at most one message, and a
    text with one is not parsed.
    """
    if len(text.encode("utf-8", "surrogatepass")) > MAX_PATH_LENGTH:
        return [f"longer than {MAX_PATH_LENGTH} bytes"]
    if not text.isascii():
        return ["not ASCII text (the segments are written in ASCII)"]
    return []


def path_problems(position, velocity, text):
    """Every problem of ``target_path`` ``text`` for the given start state (list of str)."""
    segments, problems = parse_path(text)
    return problems + compile_path(position, velocity, segments)[1]


def make_path(position=DEFAULT_POSITION, velocity=DEFAULT_VELOCITY, text=""):
    """Parse, check and compile a flight path.

    Parameters
    ----------
    position : sequence of 3 float
        Start position at t = 0, earth frame (m).
    velocity : sequence of 3 float
        Start velocity, earth frame (m/s).
    text : str
        ``target_path`` (module docstring); empty for straight flight.

    Returns
    -------
    TargetPath

    Raises
    ------
    gimbal_common.errors.ParameterError
        One ``("target_path", message)`` problem per bad segment, all at once.
    """
    segments, problems = parse_path(text)
    path, more = compile_path(position, velocity, segments)
    problems += more
    if problems:
        raise ParameterError([("target_path", why) for why in problems], where="target")
    return path


def _piece_at(path, t):
    k = bisect.bisect_right(path.starts, t) - 1
    return path.pieces[max(k, 0)]


def target_state(path, t):
    """Target position and velocity at time ``t`` (s), earth frame.

    Parameters
    ----------
    path : TargetPath
        From :func:`make_path`.
    t : float
        Time (s). Before 0: the straight line through the start state.

    Returns
    -------
    tuple of float
        ``(x, y, z, vx, vy, vz)`` in m and m/s, :data:`QUANTITIES` order. At a
        piece boundary the later piece applies (so at a ``to`` corner the new
        velocity, at an arrival exactly the point).
    """
    piece = _piece_at(path, t)
    if t < piece.t0:  # before the path begins
        piece = Piece(piece.t0, piece.p0, piece.v0)
    return piece_state(piece, t - piece.t0)


def target_acceleration(path, t):
    """Target acceleration at time ``t`` (s), earth frame (m/s^2).

    ``omega x v`` in a turn (centripetal, magnitude ``omega v_h``), zero on
    straight pieces; the velocity jump at a ``to`` corner is an impulse and
    not included.
    """
    piece = _piece_at(path, t)
    if piece.omega == 0.0 or t < piece.t0:
        return (0.0, 0.0, 0.0)
    _x, _y, _z, vx, vy, _vz = piece_state(piece, t - piece.t0)
    return (-piece.omega * vy, piece.omega * vx, 0.0)
