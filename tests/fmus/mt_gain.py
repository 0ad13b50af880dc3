"""Test slave MtGain: y = k * u, also in initialisation mode."""
from mt_base import MtSlave


class MtGain(MtSlave):
    """``y = k * u``; in initialisation mode computed on every getReal (FMI 2.0:
    the master propagates initial outputs along the connections)."""

    description = "test gain: y = k * u, evaluated in initialisation mode too"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.real_parameter("k", 1.0, "gain")
        self.real_input("u", 0.0, "input")
        self.real_output("y", 0.0, "k * u")

    def initial_outputs(self):
        self.y = self.k * self.u

    def step(self, current_time, step_size):
        self.y = self.k * self.u
        return True
