"""What a run produces and how it is judged: recorded arrays, derived signals
(:mod:`.derived`), metrics (:mod:`.metrics`), reference tubes (:mod:`.tube`),
results files (:mod:`.files`) and plots (:mod:`.plots`). Plain functions on
arrays; nothing here steps an FMU.
"""
from .metrics import MetricError
from .tube import TubeError, TubeResult

__all__ = ["MetricError", "TubeError", "TubeResult"]
