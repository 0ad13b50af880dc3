"""Parameter sweeps and Monte Carlo runs of a scenario: sweep files
(:mod:`.spec`) and their variant blocks (:mod:`.variants`), running the variants
on Dask (:mod:`.run`, :mod:`.worker`), the result cache (:mod:`.cache`) and
their tables and plots (:mod:`.output`)."""

__all__ = ["spec", "variants", "run", "worker", "cache", "output"]
