"""The Environment model the FMU wraps: ship motion evaluated in closed form.

The model has no dynamic state: the outputs at a time are
:func:`.motion.evaluate` of the realised components at that time, so
``step(t, dt)`` returns the values at ``t + dt`` whatever steps led there
(FMI: outputs after ``doStep(t, h)`` belong to ``t + h``). It keeps the last
time and outputs (``t``, ``y``) so that a saved FMU state is complete.
"""
from . import motion
from .params import components, validate

#: No inputs.
INPUTS = ()

#: (name, unit, description) of the outputs, in :attr:`EnvironmentModel.y` order;
#: the names are the GimbalPlant's base-motion inputs.
OUTPUTS = (
    ("roll", "rad", "ship deck (base) roll angle phi, about x, applied last"),
    ("pitch", "rad", "base pitch angle theta, about y"),
    ("yaw", "rad", "base yaw angle psi, about z (earth z down), applied first"),
    ("roll_rate", "rad/s", "base roll Euler-angle rate dphi/dt"),
    ("pitch_rate", "rad/s", "base pitch Euler-angle rate dtheta/dt"),
    ("yaw_rate", "rad/s", "base yaw Euler-angle rate dpsi/dt"),
    ("roll_acc", "rad/s2", "base roll Euler-angle acceleration"),
    ("pitch_acc", "rad/s2", "base pitch Euler-angle acceleration"),
    ("yaw_acc", "rad/s2", "base yaw Euler-angle acceleration"),
)

INPUT_NAMES = ()
OUTPUT_NAMES = tuple(row[0] for row in OUTPUTS)  # == motion.QUANTITIES (tested)


class EnvironmentModel:
    """Base (ship deck) motion generator.

    Parameters
    ----------
    params : dict, optional
        Overrides of :data:`gimbal_environment.params.PARAMETERS` defaults.

    Attributes
    ----------
    components : dict
        Realised ``{axis: ((A rad, f Hz, phase rad), ...)}`` (preset or
        custom, scaled, phases drawn when ``seed > 0``).
    t : float
        Time of :attr:`y` (s).
    y : tuple of float
        Outputs in :data:`OUTPUT_NAMES` order at :attr:`t`.
    """

    def __init__(self, params=None):
        self.p = validate(params)
        self.components = components(self.p)
        self.terms = motion.angular_terms(self.components)
        self.observe(0.0)

    def observe(self, t):
        """Move to time ``t`` (s) and return the outputs there."""
        self.t = t
        self.y = motion.evaluate(self.terms, t)
        return self.y

    def step(self, t, dt):
        """Outputs at ``t + dt`` (the end of the communication step from ``t``)."""
        return self.observe(t + dt)
