"""Thin pythonfmu base class shared by the gimbal-cosim FMUs.

What it adds to :class:`pythonfmu.Fmi2Slave`, and nothing more:

* variables declared with a unit, a description and FMI-conformant
  ``initial`` attributes (outputs ``initial="exact"``, which ``fmpy validate``
  requires of pythonfmu outputs), plus the ``<UnitDefinitions>`` the units
  refer to;
* the type each signal is: Real, Integer (counts), Boolean (flags) and
  Enumeration (choices, :class:`gimbal_common.enumerations.Enumeration`),
  which pythonfmu 0.7.0 does not have: the variable is a pythonfmu Integer
  (FMI 2.0 reads and sets an enumeration with ``fmi2GetInteger`` /
  ``fmi2SetInteger``) written into the description as
  ``<Enumeration declaredType=...>``, with its type in ``<TypeDefinitions>``;
* parameter validation at ``exitInitializationMode`` that names every bad
  parameter at once (:class:`gimbal_common.errors.ParameterError`), reported
  through the FMI logger with status ``fmi2Error``, with the call's status
  fmi2Error (through the FMU's front library, :mod:`gimbal_common.fmu_front`),
  after which the instance refuses to step (see :meth:`GimbalSlave.fail` for
  why nothing is raised);
* a ``<DefaultExperiment>``: the 1 kHz blocks' 1 ms step over 1 s unless a
  subclass declares its own (:attr:`GimbalSlave.default_experiment`);
* get/set FMU state covering the model's internal state (integrator, friction
  and electrical states, RNG), not only the registered variables;
* outputs computed when read (:attr:`GimbalSlave.lazy_outputs`): a step
  writes the others, and ``getReal`` of a lazy one first calls
  :meth:`GimbalSlave.refresh_lazy`, so a master that reads them only when it
  records them does not pay for them every step;
* pythonfmu's interpreter reset at process exit ordered before its
  library's C++ statics are destroyed (:mod:`gimbal_common.host_exit`), so a
  host does not abort at exit.

The physics lives in plain modules, as a model with the one step signature
of every block (:class:`gimbal_common.block_model.BlockModel`); a subclass
registers its variables and builds its model in :meth:`build_model`, and this
class calls the model's ``observe(t, u)`` at initialisation and
``step(t, h, u)`` at every ``doStep``, with the inputs in declaration order.
"""
import copy
import logging
import operator
import pickle
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Fmi2Slave
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Causality, Fmi2Initial, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Boolean, Integer, Real, String

from .enumerations import Enumeration, type_definitions
from .errors import GimbalCosimError

from .fmu_front import error_reporter
from .host_exit import finalize_before_exit
from .params import fmi_description
from .units import UNIT_BASES

#: The second copy of a failure, for hosts whose FMI logger drops it (pythonfmu forwards
#: nothing when the host instantiates with loggingOn false, as fmpy's simulate_fmu does by
#: default). Unconfigured, Python's last-resort handler writes it to stderr; a Python host
#: that takes the messages through the FMI logger (gimbal-cosim's command line) turns it off.
stderr_copy = logging.getLogger(__name__)


def _set_range(node, tag, bounds):
    """Write ``bounds = (min, max)`` (either None) as the ``min``/``max`` of the variable's type element."""
    for attr, value in zip(("min", "max"), bounds or (None, None)):
        if value is not None:
            node.find(tag).set(attr, repr(float(value)) if tag == "Real" else str(int(value)))


class _UnitReal(Real):
    """A pythonfmu Real that also writes its ``unit`` attribute (and a declared range)."""

    def __init__(self, name, unit, bounds=None, **kwargs):
        super().__init__(name, **kwargs)
        self.unit = unit
        self.bounds = bounds

    def to_xml(self):
        node = super().to_xml()
        if self.unit and self.unit != "1":
            node.find("Real").set("unit", self.unit)
        _set_range(node, "Real", self.bounds)
        return node


class _RangedInteger(Integer):
    """A pythonfmu Integer that writes a declared range (``min``/``max``)."""

    def __init__(self, name, bounds=None, **kwargs):
        super().__init__(name, **kwargs)
        self.bounds = bounds

    def to_xml(self):
        node = super().to_xml()
        _set_range(node, "Integer", self.bounds)
        return node


class _EnumerationVariable(Integer):
    """A pythonfmu Integer written as ``<Enumeration declaredType=...>``; its value is the item's."""

    def __init__(self, name, enumeration, **kwargs):
        super().__init__(name, **kwargs)
        self.enumeration = enumeration

    def to_xml(self):
        node = super().to_xml()
        node.find("Integer").tag = "Enumeration"
        node.find("Enumeration").set("declaredType", self.enumeration.name)
        return node


#: pythonfmu variable classes of the discrete output kinds (the tables' kind column).
_OUTPUT_KINDS = {"integer": Integer, "boolean": Boolean}


class GimbalSlave(Fmi2Slave):
    """Base class of the project's FMUs (see module docstring)."""

    author = "gimbal-cosim"
    license = "MIT"

    #: The model description's ``<DefaultExperiment>``: the 1 ms communication step of the
    #: 1 kHz blocks (plant, actuators, environment, controller; the thesis's loop rate) over
    #: 1 s, the longest run at which ``fmpy simulate`` keeps a 1 ms step (it doubles the
    #: step of a default experiment of more than 1000 steps). A block at another rate
    #: declares its own.
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=1e-3)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._units = set()
        self._enumerations = []
        self._parameter_names = []
        self.model = None
        self.start_time = 0.0
        finalize_before_exit(self.resources, self.modelName)
        self._report_error = error_reporter(self.resources, self.modelName) or (lambda: None)

    # ----------------------------------------------------------- declaration
    def add_parameter(self, name, start, unit, description, kind="real", bounds=None):
        """Declare a fixed parameter with its documented default ``start``.

        ``kind`` is ``"real"``, ``"integer"``, ``"string"`` or an
        :class:`~gimbal_common.enumerations.Enumeration`, whose ``start`` is
        an item name: the variable starts at that item's value. ``bounds``
        ``(min, max)`` (either None) of a Real or Integer are declared in the
        model description, so a host refuses a value outside them before it
        runs (the model's own validation checks them too).
        """
        setattr(self, name, kind.value(start) if isinstance(kind, Enumeration) else start)
        self._parameter_names.append(name)
        common = dict(causality=Fmi2Causality.parameter,
                      variability=Fmi2Variability.fixed,
                      initial=Fmi2Initial.exact,
                      description=fmi_description(description, start, kind, bounds))
        if isinstance(kind, Enumeration):
            self._enumerations.append(kind)
            var = _EnumerationVariable(name, kind, **common)
        elif kind == "real":
            self._declare_unit(unit)
            var = _UnitReal(name, unit, bounds, **common)
        elif kind == "integer":
            var = _RangedInteger(name, bounds, **common)
        elif kind == "string":
            var = String(name, **common)
        else:  # pragma: no cover - programming error
            raise ValueError(kind)
        self.register_variable(var)

    def add_input(self, name, start, unit, description):
        """Declare a continuous real input."""
        setattr(self, name, start)
        self._declare_unit(unit)
        self.register_variable(_UnitReal(
            name, unit, causality=Fmi2Causality.input,
            variability=Fmi2Variability.continuous, description=description))

    def add_output(self, name, unit, description, kind="real"):
        """Declare an output (``initial="exact"``) starting at zero / False / the first item.

        ``kind``: ``"real"`` (continuous, with ``unit``), ``"integer"`` (a
        count), ``"boolean"`` (a flag) or an
        :class:`~gimbal_common.enumerations.Enumeration` (a state, its items
        listed in the description); all but the Real ones are discrete and
        dimensionless.
        """
        if isinstance(kind, Enumeration):
            description = f"{description}: {kind.listing()}"
        common = dict(causality=Fmi2Causality.output, initial=Fmi2Initial.exact, description=description)
        if kind == "real":
            setattr(self, name, 0.0)
            self._declare_unit(unit)
            var = _UnitReal(name, unit, variability=Fmi2Variability.continuous, **common)
        elif unit != "1":  # pragma: no cover - programming error
            raise ValueError(f"{name}: a {kind} output has no unit, got {unit!r}")
        elif isinstance(kind, Enumeration):
            setattr(self, name, 0)
            self._enumerations.append(kind)
            var = _EnumerationVariable(name, kind, variability=Fmi2Variability.discrete, **common)
        else:
            setattr(self, name, False if kind == "boolean" else 0)
            var = _OUTPUT_KINDS[kind](name, variability=Fmi2Variability.discrete, **common)
        self.register_variable(var)

    def declare(self, parameters, inputs, outputs, ranges=None):
        """Register the variables from the model package's tables.

        ``parameters`` holds ``(name, default, unit, description, kind)``,
        ``ranges`` ``{name: (min, max)}`` of the parameters that have bounds;
        ``inputs`` holds ``(name, unit, description)`` (Real inputs);
        ``outputs`` holds ``(name, unit, description)`` for a Real output, or
        ``(name, unit, description, kind)`` (:meth:`add_output`).
        """
        for name, default, unit, description, kind in parameters:
            self.add_parameter(name, default, unit, description, kind, (ranges or {}).get(name))
        for name, unit, description in inputs:
            self.add_input(name, 0.0, unit, description)
        for name, unit, description, *kind in outputs:
            self.add_output(name, unit, description, *kind)
        self.input_names = tuple(v[0] for v in inputs)
        self.output_names = tuple(v[0] for v in outputs)
        if len(self.input_names) > 1:
            self.read_inputs = operator.attrgetter(*self.input_names)
        elif self.input_names:  # attrgetter of one name returns a bare value
            get = operator.attrgetter(self.input_names[0])
            self.read_inputs = lambda obj: (get(obj),)
        else:
            self.read_inputs = lambda obj: ()

    # --------------------------------------------------- fast value access
    # pythonfmu's get_real/set_real call a getter/setter closure per variable
    # and type-check each one; these go straight to the instance dict, which
    # is where every variable of this class lives (no nested names). The
    # valueReference -> name table is built on first use (all variables are
    # registered by then) and kept.
    _real_by_vr = None

    #: Output names (the last ones, in declaration order) computed on demand by
    #: :meth:`refresh_lazy` when read after a step wrote the others (:meth:`write_step_outputs`).
    lazy_outputs = ()
    _stale = False           # the lazy outputs are not yet computed for the current step
    _lazy_vrs = frozenset()

    def _real_names(self):
        names = [v.name if isinstance(v, Real) else None for v in self.vars.values()]
        self._real_by_vr = names
        self._lazy_vrs = frozenset(vr for vr, n in enumerate(names) if n in self.lazy_outputs)
        return names

    def get_real(self, vrs):
        if self._initializing:
            self._evaluate_in_initialization()
        d, names = self.__dict__, self._real_by_vr or self._real_names()
        if self._stale and not self._lazy_vrs.isdisjoint(vrs):
            self._stale = False
            self.refresh_lazy()
        try:
            return [d[names[vr]] for vr in vrs]
        except (KeyError, IndexError):  # a host's mistake: say which variable (pythonfmu makes it fmi2Fatal)
            bad = next(vr for vr in vrs if vr >= len(names) or names[vr] is None)
            what = self.vars[bad] if bad in self.vars else None
            raise TypeError(f"getReal of valueReference {bad}: "
                            + (f"{what.name} is {what.to_xml()[0].tag}, not Real" if what else "no such variable")) from None

    def get_integer(self, vrs):
        if self._initializing:
            self._evaluate_in_initialization()
        return super().get_integer(vrs)

    def get_boolean(self, vrs):
        if self._initializing:
            self._evaluate_in_initialization()
        return super().get_boolean(vrs)

    def set_real(self, vrs, values):
        d, names = self.__dict__, self._real_by_vr or self._real_names()
        for vr, value in zip(vrs, values):
            d[names[vr]] = value

    def write_outputs(self, values):
        """Copy ``values`` (``output_names`` order) into the output attributes."""
        self.__dict__.update(zip(self.output_names, values))
        self._stale = False

    def write_step_outputs(self, values):
        """Copy the outputs before :attr:`lazy_outputs` (``output_names`` order); the lazy
        ones follow from :meth:`refresh_lazy` when read."""
        self.__dict__.update(zip(self.output_names, values))
        self._stale = True

    def refresh_lazy(self):
        """Compute and write the :attr:`lazy_outputs` for the current state (subclass hook)."""
        raise NotImplementedError

    def _declare_unit(self, unit):
        if unit not in UNIT_BASES:  # pragma: no cover - programming error
            raise ValueError(f"unit {unit!r} missing from UNIT_BASES")
        if unit != "1":
            self._units.add(unit)

    def to_xml(self, model_options=dict()):
        root = super().to_xml(model_options)
        if self._units:
            defs = Element("UnitDefinitions")
            for unit in sorted(self._units):
                u = SubElement(defs, "Unit", name=unit)
                SubElement(u, "BaseUnit", {k: str(v) for k, v in UNIT_BASES[unit].items()})
            # FMI 2.0 schema order: UnitDefinitions comes first.
            root.insert(list(root).index(root.find("CoSimulation")) + 1, defs)
        types = type_definitions(self._enumerations)
        if types is not None:  # then TypeDefinitions, before LogCategories
            after = root.find("UnitDefinitions")
            if after is None:
                after = root.find("CoSimulation")
            root.insert(list(root).index(after) + 1, types)
        return root

    # ----------------------------------------------------------- life cycle
    def parameters(self):
        """The current parameter values as a ``{name: value}`` dict."""
        return {name: getattr(self, name) for name in self._parameter_names}

    def build_model(self, params):
        """Validate ``params`` and return the stepping model (subclass hook).

        Must raise :class:`gimbal_common.errors.ParameterError` naming every
        bad parameter.
        """
        raise NotImplementedError

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        """Remember the start time: the initial outputs are the model's there."""
        self.start_time = float(start_time)

    def publish(self):
        """Set the initial outputs: the model's ``observe`` at the start time and the current inputs."""
        self.write_outputs(self.model.observe(self.start_time, self.read_inputs(self)))

    _initializing = False

    def enter_initialization_mode(self):
        self._initializing = True

    def exit_initialization_mode(self):
        self._initializing = False
        try:
            self.model = self.build_model(self.parameters())
            self.publish()
        except GimbalCosimError as exc:
            self.fail(str(exc))

    def _evaluate_in_initialization(self):
        """In initialisation mode, outputs follow the current parameters and
        inputs (FMI 2.0: a master propagates initial outputs along the
        connections before the first step). Bad parameters leave the start
        values; they are reported at exitInitializationMode."""
        try:
            self.model = self.build_model(self.parameters())
            self.publish()
        except GimbalCosimError:
            pass

    def fail(self, message):
        """Put the instance in the failed state and report ``message``.

        The message goes to the FMI logger with status ``fmi2Error`` (and to
        :data:`stderr_copy`, for hosts that drop log messages), the FMI call in
        progress returns fmi2Error (the FMU's front library,
        :mod:`gimbal_common.fmu_front`; without one pythonfmu answers fmi2OK,
        or fmi2Discard from doStep), and every later ``doStep`` is refused.

        Nothing is raised: pythonfmu 0.7.0 turns an exception into fmi2Fatal
        (the FMU corrupted: a host may not even free the instance), and on
        that path it drops its references to this slave, its class and its log
        queue without clearing them, so that fmi2FreeInstance drops them again
        (docs/INTEROP.md, "How an FMU fails").
        """
        self.failure = message
        self.log(message, Fmi2Status.error)
        stderr_copy.error("[instance %s] %s", self.instance_name, message)
        self._report_error()

    failure = None

    def step(self, current_time, step_size):
        """Advance the model by one communication step with the current inputs."""
        self.write_outputs(self.model.step(current_time, step_size, self.read_inputs(self)))

    def do_step(self, current_time, step_size):
        if self.failure is not None:
            self.log(f"doStep refused: {self.failure}", Fmi2Status.error)
            self._report_error()
            return False
        try:
            self.step(current_time, step_size)
        except Exception as exc:  # never let it reach pythonfmu (see fail())
            self.fail(f"doStep at t = {current_time:.9g} s failed: {exc!r}")
            return False
        return True

    # ----------------------------------------------------------- FMU state
    def _get_fmu_state(self):
        return {"vars": super()._get_fmu_state(),
                "model": copy.deepcopy(self.model)}

    def _set_fmu_state(self, state):
        super()._set_fmu_state(state["vars"])
        self.model = copy.deepcopy(state["model"])
        self._stale = bool(self.lazy_outputs)   # recomputed from the restored model when read

    @staticmethod
    def _fmu_state_to_bytes(state):
        return pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)

    @staticmethod
    def _fmu_state_from_bytes(state):
        return pickle.loads(state)
