"""The interface of a co-simulation algorithm (libcosim's ``algorithm``)."""
from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, ClassVar

if TYPE_CHECKING:
    from ..clock import Clock
    from ..instance import Instance


class Algorithm(ABC):
    """Decides who steps when, in which order, with whose outputs.

    The execution calls, in this order: :meth:`setup` once, with the
    instances wired and their slaves instantiated; :meth:`initialize` once;
    then for every tick ``k`` from 0 to ``clock.stop_tick - 1``:
    :meth:`step_commencing` ``(k)``, the manipulators, :meth:`do_step`
    ``(k)``, the observers. An algorithm owns the FMI initialisation, which
    instances are due at a tick, in which order they step, and when their
    outputs become visible to the others (:meth:`Instance.publish
    <gimbal_cosim.master.instance.Instance.publish>`) and to the observers.

    Attributes
    ----------
    name : str
        The scenario's name for it (``algorithm.coupling``), set by
        :func:`gimbal_cosim.master.algorithms.register`.
    same_as_libcosim : bool
        Whether libcosim's fixed-step algorithm and fmpy.ssp couple this way,
        so that a system exported to them (:mod:`gimbal_cosim.interop`) runs
        the same coupling.
    options_type : type or None
        The dataclass of the coupling's options (``algorithm.<name>`` in a
        scenario: its fields are the keys, their defaults the defaults; its
        ``problems()`` lists the invalid values); None: it takes none.
    variable_step : bool
        Whether the communication step varies during a run (every FMU must
        then declare canHandleVariableCommunicationStepSize).
    measures_bonds : bool
        Whether it measures the power bonds' residual energy itself (its
        ``accounts``, :class:`gimbal_cosim.master.bonds.BondAccount`).
    """

    name: ClassVar[str] = ""
    same_as_libcosim: ClassVar[bool] = False
    options_type: ClassVar[type | None] = None
    variable_step: ClassVar[bool] = False
    measures_bonds: ClassVar[bool] = False

    @classmethod
    def for_system(cls, system: Any) -> Algorithm:
        """The algorithm for a resolved system; ``cls()`` by default.

        A coupling with options or that reads the system's power bonds
        (``system.scenario.coupling_options``, ``system.scenario.bonds``) takes
        them here.
        """
        return cls()

    @abstractmethod
    def setup(self, instances: Sequence[Instance], clock: Clock) -> None:
        """Take the instances (in the system's order) and the run's clock."""

    @abstractmethod
    def initialize(self) -> None:
        """FMI 2.0 initialisation of every instance, up to their initial outputs
        propagated and the inputs of the first step set."""

    def breakpoints(self, next_needed: Callable[[int], int]) -> None:
        """Learn where the manipulators act: ``next_needed(k)`` is the first tick ``>= k`` at
        which one may (an event). A coupling whose macro steps span several
        ticks ends them there, so that an event acts from its own tick. Called
        after :meth:`setup`; nothing by default (every fixed-step coupling
        steps at every tick its instances are due).
        """

    def step_commencing(self, tick: int) -> None:
        """The macro step from ``tick`` is about to start, before the manipulators act.

        The place to make visible the outputs that reach the others at
        ``tick``, so that a manipulation at ``tick`` applies from the next
        ones on. Nothing by default.
        """

    @abstractmethod
    def do_step(self, tick: int) -> None:
        """The macro step from ``tick`` to ``tick + 1``: step the due instances and
        make visible to the observers what belongs to ``tick + 1``."""

    #: Whether :meth:`span` can ever go past its ``tick`` in this run (set by :meth:`setup`);
    #: the execution asks the parts which ticks they need only then.
    takes_spans: bool = False

    def span(self, tick: int, limit: int) -> int:
        """How far from ``tick`` (at most to ``limit``) :meth:`take_span` can go in one call.

        A span holds only plain macro steps: no step commencing, no
        visibility to change, the same instances due at every tick, so that
        the execution may leave out :meth:`step_commencing` and :meth:`do_step`
        for them. ``tick`` (the default): none; the execution then calls
        those two for the step from ``tick``.
        """
        return tick

    def take_span(self, start: int, end: int) -> int | None:
        """The macro steps from ``start`` to ``end`` (``end <= span(start, ...)``); the tick reached, if
        not ``end`` (None: ``end``): a span may end early, where an observer must take the tick
        itself.

        Raises
        ------
        GimbalCosimError
            A failed step, with ``tick`` the tick it started at.
        """
        raise NotImplementedError

    def sample_in_spans(self, observers: Sequence) -> None:
        """Let the spans take the samples of an observer that offers them
        (:meth:`Observer.kernel_samples <gimbal_cosim.master.observers.Observer.kernel_samples>`),
        after the observers have started; nothing by default."""

    def abandoned(self) -> None:
        """The run is abandoned in a call that never returns (the watchdog's last resort, from its
        thread): hand the observers what a span has taken for them so far; nothing by default."""

    def save_state(self) -> object:
        """The algorithm's own state between macro steps (for
        :meth:`Execution.save_state <gimbal_cosim.master.execution.Execution.save_state>`);
        none by default."""
        return None

    def restore_state(self, state: object) -> None:
        """Return to a state :meth:`save_state` gave."""


__all__ = ["Algorithm"]
