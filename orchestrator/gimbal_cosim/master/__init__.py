"""The master, in libcosim's parts: an execution that owns the instances and
the clock (:mod:`.execution`), the coupling algorithms that decide who steps
when (:mod:`.algorithms`), the FMU instances in this process (:mod:`.slave`)
or in worker processes (:mod:`.remote`, :mod:`.slave_worker`), and the
observers (:mod:`.observers`) and manipulators (:mod:`.manipulators`) that
plug in. It imports nothing of the scenario files: it runs a resolved system.
"""
from .algorithms import COUPLINGS
from .errors import NonFiniteError, RunInterrupted, SlaveError
from .execution import Execution, RunResult
from .manipulators import ACTIONS, EventPlayer, Manipulator
from .observers import Observer, ProgressBar, Recorder
from .remote import RemoteSlave
from .slave import Port, Slave

__all__ = ["COUPLINGS", "ACTIONS", "Execution", "RunResult", "Observer", "Manipulator", "Recorder",
           "ProgressBar", "EventPlayer", "Slave", "RemoteSlave", "Port", "SlaveError", "NonFiniteError",
           "RunInterrupted"]
