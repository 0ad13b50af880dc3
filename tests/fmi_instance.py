"""One FMU instance through fmpy's FMU2Slave alone (no master): every FMI type read and set.

The block-level tests use it to see the FMUs as another tool does:
Booleans through fmi2GetBoolean, Integers and Enumerations through
fmi2GetInteger, an Enumeration set by item name or value. The FMU's log
messages are kept in :attr:`Instance.messages` as ``(status, text)``.
"""
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, defaultCallbacks


class Instance:
    """An instantiated co-simulation FMU; ``with`` terminates and frees it.

    The library stays loaded when the instance is freed (unloading
    pythonfmu's library while the interpreter holds objects it made crashes
    later, at garbage collection).
    """

    def __init__(self, path, name="dut"):
        self.dir = extract(str(path))
        self.md = read_model_description(self.dir)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.messages = []

        def log(env, instance, status, category, message):
            self.messages.append((status, (message or b"").decode(errors="replace")))

        self._callbacks = fmi2CallbackFunctions()   # referenced as long as the instance lives
        self._callbacks.logger = fmi2CallbackLoggerTYPE(log)
        self._callbacks.allocateMemory = defaultCallbacks.allocateMemory
        self._callbacks.freeMemory = defaultCallbacks.freeMemory
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=self._callbacks, loggingOn=True)
        self._initialized = False

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @property
    def errors(self):
        """The texts of the log messages of status error (3) or fatal (4)."""
        return [text for status, text in self.messages if status >= 3]

    def items(self, name):
        """``{item name: value}`` of the Enumeration variable ``name``."""
        return {item.name: int(item.value) for item in self.vars[name].declaredType.items}

    def set(self, values):
        """Set variables by name: Reals, Integers, Booleans, Strings; an Enumeration by item name or value."""
        for name, value in values.items():
            v = self.vars[name]
            if v.type == "Enumeration":
                value = self.items(name)[value] if isinstance(value, str) else value
                self.fmu.setInteger([v.valueReference], [value])
            elif v.type == "Integer":
                self.fmu.setInteger([v.valueReference], [value])
            elif v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [value])
            elif v.type == "String":
                self.fmu.setString([v.valueReference], [value])
            else:
                self.fmu.setReal([v.valueReference], [value])

    def get(self, names):
        """The values of ``names`` in order, each as its FMI type gives it (float, int, bool, str)."""
        out = []
        for name in names:
            v = self.vars[name]
            vr = [v.valueReference]
            if v.type in ("Integer", "Enumeration"):
                out.append(self.fmu.getInteger(vr)[0])
            elif v.type == "Boolean":
                out.append(bool(self.fmu.getBoolean(vr)[0]))
            elif v.type == "String":
                out.append(self.fmu.getString(vr)[0].decode())
            else:
                out.append(self.fmu.getReal(vr)[0])
        return tuple(out)

    def initialize(self, start=0.0, stop=None):
        """setupExperiment, enterInitializationMode, exitInitializationMode."""
        self.fmu.setupExperiment(startTime=start, stopTime=stop)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self._initialized = True

    def step(self, t, h, inputs=None):
        """Set ``inputs`` (``{name: value}``, any type) and doStep from ``t`` over ``h``."""
        self.set(inputs or {})
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def close(self):
        if self.fmu is None:
            return
        if self._initialized:
            self.fmu.terminate()
        self.fmu.fmi2FreeInstance(self.fmu.component)
        self.fmu = None


def fmu_path(fmu_dir, name):
    """``fmu_dir/<name>.fmu`` as a Path."""
    return Path(fmu_dir) / f"{name}.fmu"
