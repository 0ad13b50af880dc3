"""Coupling algorithms: who steps when, in which order, with whose outputs."""


class GaussSeidel:
    """Due instances step one after another in the system's order; each takes
    the newest outputs visible to it (module docstring)."""

    name = "gauss-seidel"
    lead = 1  # outputs are coupled one base step before their time

    def step(self, tick, due, time_of):
        t = time_of(tick)
        for inst in due:
            if inst.inp is not None:
                inst.pull()
                inst.push()
            t1 = time_of(tick + inst.n)
            inst.do_step(t, t1)
            inst.stepped(t1)


class Jacobi:
    """All due instances take their inputs first, then all step."""

    name = "jacobi"
    lead = 0  # outputs are coupled at their time

    def step(self, tick, due, time_of):
        t = time_of(tick)
        for inst in due:
            if inst.inp is not None:
                inst.pull()
        ends = []
        for inst in due:
            if inst.inp is not None:
                inst.push()
            t1 = time_of(tick + inst.n)
            inst.do_step(t, t1)
            ends.append(t1)
        for inst, t1 in zip(due, ends):
            inst.stepped(t1)


#: Every coupling algorithm by its scenario name (``algorithm.coupling``).
COUPLINGS = {"gauss-seidel": GaussSeidel, "jacobi": Jacobi}
