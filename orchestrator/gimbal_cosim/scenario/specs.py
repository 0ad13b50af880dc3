"""What a scenario file says, checked for form: the specs of its sections."""
from dataclasses import dataclass, field
from pathlib import Path

from ..results import derived as derived_mod


@dataclass
class InstanceSpec:
    name: str
    fmu: Path
    step: float
    step_ns: int
    parameters: dict          # name -> (value, where)
    start: dict               # name -> (value, where)
    where: tuple
    separate_process: bool = False   # run the FMU in a worker process (gimbal_cosim.master.remote)


@dataclass
class ConnectionSpec:
    src: tuple                # (instance, variable)
    dst: tuple
    where: tuple

    def __str__(self):
        return f"{self.src[0]}.{self.src[1]} -> {self.dst[0]}.{self.dst[1]}"


@dataclass
class EventSpec:
    time: float
    tick: int
    instance: str
    variable: str
    action: str
    value: object
    where: tuple


@dataclass
class MetricSpec:
    metric: str
    signal: str
    minus: object             # "inst.var" subtracted from signal, or None
    kwargs: dict
    min: float
    max: float
    where: tuple

    @property
    def label(self):
        sig = self.signal + (f" - {self.minus}" if self.minus else "")
        extra = ", ".join(f"{k}={v}" for k, v in sorted(self.kwargs.items()))
        return f"{self.metric}({sig}{', ' + extra if extra else ''})"


@dataclass
class ReferenceSpec:
    file: Path
    signals: list
    time_tol: float
    value_tol: float
    rel_tol: float
    where: tuple


@dataclass
class DerivedSpec:
    """A signal computed after the run (:mod:`gimbal_cosim.results.derived`)."""

    name: str
    function: str
    args: dict                # {argument: "inst.var" or [3 x "inst.var"]}
    scale: float
    unit: str
    where: tuple
    index: int = 0            # position in the file's derived list, for messages

    @property
    def signal(self):
        return f"{derived_mod.PREFIX}.{self.name}"

    def inputs(self):
        """Every recorded signal the computation reads."""
        out = []
        for v in self.args.values():
            out += v if isinstance(v, list) else [v]
        return out


@dataclass
class PlotSpec:
    title: str
    signals: list
    ylabel: str
    file: str
    where: tuple
    x: list = None            # x-y plot: one x signal per entry of signals (None: against time)
    equal_axes: bool = False
    t_from: float = None      # plot only the samples from this time on


@dataclass
class Scenario:
    path: Path
    description: str
    start_time: float
    stop_time: float
    instances: dict
    connections: list
    coupling: str
    order: list
    base_step: float
    events: list
    record_interval: float
    record_signals: object    # list of "inst.var" or None (every output)
    metrics: list
    reference: object
    plots: list
    derived: list = field(default_factory=list)
    data: dict = field(repr=False, default=None)  # merged document, for run.json
