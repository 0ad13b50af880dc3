"""The thesis's stabilisation controller and the designed one side by side: ``gimbal-cosim report
stabilisation`` (docs/STABILISATION-MEASURED.md, its figures in docs/img/).

:mod:`.runs` runs both on the same seeds (the rough sea, the isolating and robustness sweeps, the
tracking demo, the frequency response, the design's margins); :mod:`.report` writes the tables and
the plots. It uses the master and the frequency-response measurement; nothing else in the package
imports it.
"""

__all__ = ["runs", "report"]
