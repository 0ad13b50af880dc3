"""Random Environment parameters and flight paths, for the tests of its native twin.

Shared by tests/test_native_environment.py (the C module through ctypes) and
tests/test_native_environment_fmu.py (EnvironmentC.fmu through fmpy): the
values as the Environment FMU hands them to ``validate`` (every parameter,
``preset`` as its FMI value), random valid configurations and paths drawn
from the grammar of :mod:`gimbal_environment.target`, and the Python
reference's problems.
"""
from gimbal_common.errors import ParameterError
from gimbal_environment import DEFAULTS, validate
from gimbal_environment.motion import PRESET_NAMES


def fmi_values(overrides):
    """Every parameter in table order, as the Environment FMU hands them to validate."""
    values = dict(DEFAULTS, **overrides)
    values["preset"] = PRESET_NAMES.value(values["preset"]) if isinstance(values["preset"], str) \
        else values["preset"]
    return values


def python_problems(values):
    """The ``(name, message)`` problems of ``validate(values)``, [] when valid."""
    try:
        validate(values)
    except ParameterError as err:
        return err.problems
    return []


SPACES = (" ", " ", "  ", "\t", " \x0b", "\x0c ", "\x1c", "\r\n")


def _spell(rng, x):
    """A text float() reads as about x (several spellings, underscores, signs, exponents)."""
    form = rng.randrange(6)
    if form == 0:
        return repr(x)
    if form == 1:
        return f"{x:.3f}"
    if form == 2:
        return f"{x:.5E}"
    if form == 3:
        text = f"{x:+.2f}"
        return text.replace("0.", ".") if abs(x) < 1 else text
    if form == 4:
        return f"{int(x):_}" if abs(x) >= 1000 else f"{int(x)}."
    return f"{x:.12g}"


def _case(rng, word):
    return "".join(c.upper() if rng.random() < 0.3 else c for c in word)


def random_path(rng, n=None, kinds=("straight", "turn", "to")):
    """A random target_path text from the grammar: kinds, spellings, blanks, case, spaces."""
    segments = []
    for _ in range(rng.randrange(0, 9) if n is None else n):
        kind = rng.choice(kinds)
        if kind == "to":
            numbers = [rng.uniform(-8000, 8000), rng.uniform(-8000, 8000), rng.uniform(-3000, 0)]
        else:
            numbers = [rng.choice((0.0, rng.uniform(0, 40), rng.uniform(0, 1e-3), rng.uniform(0, 300)))]
            if kind == "turn":
                numbers.append(rng.choice((0.0, rng.uniform(-30, 30), rng.uniform(-1, 1))))
        sep = rng.choice(SPACES)
        segments.append(rng.choice(("", " ", "\t")) + _case(rng, kind) + sep
                        + sep.join(_spell(rng, x) for x in numbers) + rng.choice(("", " ")))
        if rng.random() < 0.1:
            segments.append(rng.choice(("", " ", "\t ")))
    return ";".join(segments) + rng.choice(("", "", ";", "; "))


def random_config(rng):
    """Valid parameters (fmi_values): any preset, scale and seed, custom components, a start
    state that is never at rest, a random path."""
    preset = rng.choice(PRESET_NAMES.names)
    values = {"preset": preset, "scale": rng.choice((1.0, 0.0, 0.5, rng.uniform(0, 3))),
              "seed": rng.choice((0, 0, 1, 2**31 - 1, rng.randrange(1, 2**31)))}
    if preset == "custom" or rng.random() < 0.3:  # a named preset ignores them
        for axis in ("roll", "pitch", "yaw"):
            for i in (1, 2, 3):
                values[f"{axis}_amp_{i}"] = rng.choice((0.0, rng.uniform(0, 0.3)))
                values[f"{axis}_freq_{i}"] = rng.choice((0.0, rng.uniform(0, 1.5)))
                values[f"{axis}_phase_{i}"] = rng.uniform(-10, 10)
    for axis in "xyz":
        values[f"target_{axis}0"] = rng.uniform(-9000, 9000)
        values[f"target_v{axis}0"] = rng.choice((0.0, rng.uniform(-120, 120)))
    values["target_vy0"] = rng.uniform(20, 120)  # never at rest: every `to` can be flown
    values["target_path"] = random_path(rng)
    return fmi_values(values)
