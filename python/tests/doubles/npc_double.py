"""Python stand-ins for the Rust FMUs, built with pythonfmu around the numpy
reference components. They let the fmpy master be tested on its own: same
variable names as the brief's interface (tests/interface.py), outputs computed
on a copy of the committed state (reading has no side effect), state
committed by doStep.
"""

import copy

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String

from interface import INTERFACE
from npc_fmu.descriptions import PacketWidths, array_length

_TYPES = {"Real": (Real, 0.0), "Integer": (Integer, 0), "Boolean": (Boolean, False), "String": (String, "")}


class Double(Fmi2Slave):
    """Subclasses give `build(values)` -> component and `evaluate(component, t,
    values)` -> dict of outputs, which advances `component` by one sample."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.values = {}
        self.component = None
        self.t = 0
        self._outputs = None
        for name, (kind, causality) in INTERFACE[type(self).__name__].items():
            self._register(name, kind, causality)

    def _register(self, name, kind, causality):
        cls, start = _TYPES[kind]
        self.values[name] = 1.0 if name in ("Ts", "A[0]") else 1 if name == "delay" else start
        if name == "compensate":
            self.values[name] = True
        if causality == "output":
            variability = Fmi2Variability.continuous if kind == "Real" else Fmi2Variability.discrete
            self.register_variable(cls(
                name, causality=Fmi2Causality.output, variability=variability,
                getter=lambda: self._output(name)))
            return
        variability = {
            "parameter": Fmi2Variability.fixed,
            "input": Fmi2Variability.continuous if kind == "Real" else Fmi2Variability.discrete,
        }[causality]

        def setter(value):
            self.values[name] = value
            self._outputs = None

        self.register_variable(cls(
            name, causality=getattr(Fmi2Causality, causality), variability=variability,
            getter=lambda: self.values[name], setter=setter))

    def array(self, name):
        """The values of name[0], name[1], ... as the interface declares them."""
        return tuple(self.values[f"{name}[{i}]"] for i in range(array_length(self.values, name)))

    @staticmethod
    def widths():
        return PacketWidths.of(INTERFACE["NpcCompensator"])

    def exit_initialization_mode(self):
        self.component = self.build(self.values)

    def _output(self, name):
        if self._outputs is None:
            self._outputs = self.evaluate(copy.deepcopy(self.component), self.t, self.values)
        return self._outputs[name]

    def do_step(self, current_time, step_size):
        Ts = self.values["Ts"]
        if round(current_time / Ts) != self.t or abs(step_size - Ts) > 1e-9 * Ts:
            return False
        self.evaluate(self.component, self.t, self.values)
        self.t += 1
        self._outputs = None
        return True
