"""The thesis studies: ``report thesis`` (:mod:`.report`: the thesis's tables,
:mod:`.tables`, rerun by :mod:`.runs`, each notable difference with a run
that isolates its cause) and the thesis sweep files' report with the Monte
Carlo reading (:mod:`.sweeps`). It uses the master; nothing else in the
package imports it."""

__all__ = ["tables", "runs", "report", "sweeps"]
