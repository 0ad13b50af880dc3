"""Test slave MtClock: reports the time arguments of its last doStep."""
from mt_base import MtSlave


class MtClock(MtSlave):
    """``t_start`` = current_time and ``t_end`` = current_time + step_size of
    the last step (both the start time before any step); ``count`` steps
    taken, also as the Integer output ``steps``."""

    description = "test clock: outputs the time arguments of its last doStep"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.real_output("t_start", 0.0, "current_time of the last doStep, s")
        self.real_output("t_end", 0.0, "current_time + step_size of the last doStep, s")
        self.real_output("count", 0.0, "steps taken")
        self.integer_output("steps", 0, "steps taken (an Integer output)")

    def initial_outputs(self):
        self.t_start = self.t_end = self.start_time

    def step(self, current_time, step_size):
        self.t_start = current_time
        self.t_end = current_time + step_size
        self.count += 1.0
        self.steps += 1
        return True
