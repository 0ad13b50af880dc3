"""Test slave MtFaulty: fails on purpose at given times, without raising."""
import ctypes
import math
import os
import time

from pythonfmu.enums import Fmi2Status

from mt_base import MtSlave

NEVER = 1e9


class MtFaulty(MtSlave):
    """``y = current_time + step_size`` (the time its outputs belong to).

    From the step ending at ``t_nan`` on (from initialisation if ``t_nan`` is
    not after the start time), ``y`` is NaN; the step starting at
    ``t_discard`` is refused (doStep returns False: fmi2Discard) after an
    fmi2Error log message; the step starting at ``t_warn`` logs an
    fmi2Warning message and goes on. The step starting at ``t_exit`` ends
    the hosting process at once (``os._exit(3)``, as a crashing FMU would),
    the one at ``t_crash`` dereferences a null pointer (SIGSEGV), the one at
    ``t_hang`` never returns.
    """

    description = "test slave failing on purpose: NaN output, refused step, warning"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.real_parameter("t_nan", NEVER, "first output time with y = NaN, s")
        self.real_parameter("t_discard", NEVER, "start time of the refused step, s")
        self.real_parameter("t_warn", NEVER, "start time of the step that logs a warning, s")
        self.real_parameter("t_exit", NEVER, "start time of the step that ends the process, s")
        self.real_parameter("t_crash", NEVER, "start time of the step that segfaults, s")
        self.real_parameter("t_hang", NEVER, "start time of the step that never returns, s")
        self.real_output("y", 0.0, "current_time + step_size, or NaN")

    def initial_outputs(self):
        self.y = math.nan if self.start_time >= self.t_nan else self.start_time

    def step(self, current_time, step_size):
        tol = 1e-9 * step_size
        if abs(current_time - self.t_discard) < tol:
            self.log(f"step from t = {current_time:.6f} s refused on purpose", Fmi2Status.error)
            return False
        if abs(current_time - self.t_exit) < tol:
            os._exit(3)
        if abs(current_time - self.t_crash) < tol:
            ctypes.string_at(0)
        if abs(current_time - self.t_hang) < tol:
            while True:
                time.sleep(3600)
        if abs(current_time - self.t_warn) < tol:
            self.log(f"warning on purpose at t = {current_time:.6f} s", Fmi2Status.warning)
        t_end = current_time + step_size
        self.y = math.nan if t_end > self.t_nan - tol else t_end
        return True
