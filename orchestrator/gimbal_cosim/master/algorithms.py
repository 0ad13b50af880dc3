"""Coupling algorithms: who steps when, in which order, with whose outputs."""


def gauss_seidel_order(names, connections):
    """Instance order for Gauss-Seidel: Kahn's topological sort of the instance graph.

    An edge for every connection, source before destination; where the
    remaining instances form a loop, the one listed first in the scenario is
    taken next, so its inputs from the loop are the values of the previous
    macro step.
    """
    deps = {n: set() for n in names}
    for c in connections:
        if c.src[0] != c.dst[0]:
            deps[c.dst[0]].add(c.src[0])
    order, left = [], list(names)
    while left:
        ready = [n for n in left if not (deps[n] & set(left))]
        pick = ready[0] if ready else left[0]  # loop: cut at the first listed
        order.append(pick)
        left.remove(pick)
    return order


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
