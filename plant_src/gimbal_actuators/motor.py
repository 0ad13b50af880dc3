"""Brushed DC motor in torque-command mode with a digital PI current loop.

Electrical part (thesis section 2.4)::

    L di/dt = V - R i - Kb w

Over one controller period ``h`` the voltage ``V`` (zero-order hold) and the
speed ``w`` are constant, so the current is integrated exactly::

    i_ss = (V - Kb w) / R,   i <- i_ss + (i - i_ss) * a,   a = exp(-R h / L).

Controller, sampled every ``h``::

    e  = i_cmd - i
    V  = clip(Kp e + xi + Kb w, -V_supply, V_supply)      (back-EMF feed-forward)
    xi <- xi + Ki h e     unless V is clipped in the direction of e  (anti-windup)

Gains by pole-zero cancellation, done in discrete time (:func:`current_pi_gains`):
the PI zero cancels the sampled electrical pole ``a`` exactly and the single
closed-loop pole is put at ``p = exp(-2 pi f_bw h)``, so that the sampled step
response is exactly ``1 - exp(-2 pi f_bw t)``.  For ``h -> 0`` the gains tend
to the continuous design ``Kp = 2 pi f_bw L``, ``Ki = 2 pi f_bw R``.  The
continuous gains used as they are at 10 kHz with a 1 kHz bandwidth would give a
loop about 30 % faster than designed (closed-loop pole ``1 - 2 pi f_bw h``
instead of ``exp(-2 pi f_bw h)``) and a bandwidth that changes with ``h``.

Functions take and return plain floats (:mod:`math` only) to port to C.
"""
import math

TWO_PI = 2.0 * math.pi


def substeps(dt, loop_hz):
    """Split a communication step into controller periods.

    Parameters
    ----------
    dt : float
        Communication step, s (> 0).
    loop_hz : float
        Nominal controller rate, Hz.

    Returns
    -------
    n : int
        ``max(1, ceil(dt * loop_hz - 1e-9))`` substeps.
    h : float
        Substep length ``dt / n``, s (at most ``1 / loop_hz``).
    """
    n = max(1, math.ceil(dt * loop_hz - 1e-9))
    return n, dt / n


def current_pi_gains(R, L, bw_hz, h):
    """Discrete PI gains by exact pole-zero cancellation.

    Parameters
    ----------
    R : float
        Armature resistance, Ohm.
    L : float
        Armature inductance, H.
    bw_hz : float
        Closed-loop current bandwidth, Hz.
    h : float
        Controller period, s.

    Returns
    -------
    a : float
        Sampled electrical pole ``exp(-R h / L)`` (1).
    kp : float
        Proportional gain ``R (1 - p) / (1 - a)``, V/A (Ohm).
    ki_h : float
        Integral gain times period ``Ki h = kp (1 - a) = R (1 - p)``, V/A,
        with ``p = exp(-2 pi bw_hz h)``.
    """
    one_minus_a = -math.expm1(-R * h / L)
    one_minus_p = -math.expm1(-TWO_PI * bw_hz * h)
    return 1.0 - one_minus_a, R * one_minus_p / one_minus_a, R * one_minus_p


def current_command(torque_cmd, T_peak, Km):
    """Current set-point ``clip(torque_cmd, -T_peak, T_peak) / Km``, A."""
    if torque_cmd > T_peak:
        torque_cmd = T_peak
    elif torque_cmd < -T_peak:
        torque_cmd = -T_peak
    return torque_cmd / Km


def current_loop_substeps(i, xi, i_cmd, w, n, a, kp, ki_h, R, Kb, V_supply):
    """Run ``n`` periods of the digital current loop and the exact RL circuit.

    Parameters
    ----------
    i : float
        Armature current at the start, A.
    xi : float
        PI integrator state (voltage), V.
    i_cmd : float
        Current set-point, A, held.
    w : float
        Motor (relative axis) speed, rad/s, held.
    n : int
        Number of controller periods.
    a, kp, ki_h : float
        From :func:`current_pi_gains` for the period length.
    R : float
        Resistance, Ohm.
    Kb : float
        Back-EMF constant, V s/rad.
    V_supply : float
        Voltage limit, V.

    Returns
    -------
    i : float
        Current at the end, A.
    xi : float
        Integrator at the end, V.
    V : float
        Voltage applied during the last period, V (0 if ``n == 0``).
    """
    emf = Kb * w
    V = 0.0
    for _ in range(n):
        e = i_cmd - i
        V = kp * e + xi + emf
        if V > V_supply:
            V = V_supply
            if e < 0.0:
                xi += ki_h * e
        elif V < -V_supply:
            V = -V_supply
            if e > 0.0:
                xi += ki_h * e
        else:
            xi += ki_h * e
        i_ss = (V - emf) / R
        i = i_ss + (i - i_ss) * a
    return i, xi, V


def motor_torque(i, angle, Km, T_peak, ripple_pct, ripple_cycles):
    """Produced torque with ripple and saturation, N m.

    ``clip(Km i (1 + ripple_pct/100 sin(ripple_cycles angle)), -T_peak, T_peak)``

    Parameters
    ----------
    i : float
        Armature current, A.
    angle : float
        Axis (rotor) angle, rad.
    Km : float
        Torque constant, N m/A.
    T_peak : float
        Peak torque, N m.
    ripple_pct : float
        Ripple amplitude, percent of the torque.
    ripple_cycles : float
        Ripple cycles per revolution.
    """
    torque = Km * i
    if ripple_pct != 0.0:
        torque *= 1.0 + 0.01 * ripple_pct * math.sin(ripple_cycles * angle)
    if torque > T_peak:
        return T_peak
    if torque < -T_peak:
        return -T_peak
    return torque
