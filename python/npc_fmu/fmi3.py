"""An FMI 3.0 co-simulation FMU (fmpy's FMU3Slave) behind the calls the loop
makes of an FMI 2.0 one: variables by element name (`ctrl.u[3]`, as FMI
2.0's scalars are named), values by element, so the same loop runs FMUs of
either version. An FMI 3.0 array is one variable: a get reads the arrays it
touches whole and picks the elements; a set writes whole arrays, the
elements it does not name as they are."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from fmpy.fmi3 import FMU3Slave

FMI2_TYPE = {"Float64": "Real", "Int32": "Integer", "Boolean": "Boolean", "String": "String"}
"""The FMI 2.0 type of each FMI 3.0 type these FMUs use."""


@dataclass(frozen=True)
class Element:
    """One element of an FMI 3.0 variable (a scalar is its only element)."""

    value_reference: int
    index: int
    size: int


@dataclass(frozen=True)
class ElementVariable:
    """An element as the loop sees a variable: its FMI 2.0 type and its key."""

    type: str
    valueReference: Element


def elements(description) -> dict[str, ElementVariable]:
    """name -> variable for every element of `description`'s variables,
    `name[i]` for an array's; `time` is left out."""
    found = {}
    for v in description.modelVariables:
        if v.causality == "independent":
            continue
        if v.type not in FMI2_TYPE:
            raise ValueError(f"{v.name}: FMI 3.0 type {v.type} is not one of {sorted(FMI2_TYPE)}")
        sizes = [int(d.start) for d in v.dimensions]
        if len(sizes) > 1:
            raise ValueError(f"{v.name}: {len(sizes)} dimensions; the loop reads vectors only")
        size = sizes[0] if sizes else 1
        for i in range(size):
            name = f"{v.name}[{i}]" if sizes else v.name
            found[name] = ElementVariable(FMI2_TYPE[v.type], Element(v.valueReference, i, size))
    return found


class Fmi3Slave:
    """FMU3Slave with the FMI 2.0 slave's method names and element keys."""

    def __init__(self, description, unzipdir: str, name: str, log: Callable[[int, str], None]):
        self._slave = FMU3Slave(
            guid=description.instantiationToken,
            unzipDirectory=unzipdir,
            modelIdentifier=description.coSimulation.modelIdentifier,
            instanceName=name,
        )

        def message(_environment, status, _category, text):
            log(status, text.decode("utf-8", "replace"))

        # fmpy keeps the callback on the slave, safe from the collector.
        self._slave.instantiate(logMessage=message)
        self._start = 0.0
        getters = {"Real": "getFloat64", "Integer": "getInt32", "Boolean": "getBoolean",
                   "String": "getString"}
        setters = {"Real": "setFloat64", "Integer": "setInt32", "Boolean": "setBoolean",
                   "String": "setString"}
        for kind in getters:
            setattr(self, f"get{kind}", self._getter(getters[kind]))
            setattr(self, f"set{kind}", self._setter(getters[kind], setters[kind]))

    def setupExperiment(self, startTime: float = 0.0, **_):
        # FMI 3.0 takes the start time when initialization begins.
        self._start = startTime

    def enterInitializationMode(self):
        self._slave.enterInitializationMode(startTime=self._start)

    def exitInitializationMode(self):
        self._slave.exitInitializationMode()

    def doStep(self, currentCommunicationPoint: float, communicationStepSize: float):
        self._slave.doStep(currentCommunicationPoint, communicationStepSize)

    def terminate(self):
        self._slave.terminate()

    def freeInstance(self):
        self._slave.freeInstance()

    @staticmethod
    def _arrays(keys: Sequence[Element]) -> list[Element]:
        """The variables `keys` touch, each once, in order (their element 0)."""
        seen: dict[int, Element] = {}
        for key in keys:
            seen.setdefault(key.value_reference, Element(key.value_reference, 0, key.size))
        return list(seen.values())

    def _getter(self, function: str) -> Callable[[Sequence[Element]], list]:
        get = getattr(self._slave, function)

        def values(keys: Sequence[Element]) -> list:
            arrays = self._arrays(keys)
            flat = get([a.value_reference for a in arrays], sum(a.size for a in arrays))
            offset, at = 0, {}
            for a in arrays:
                at[a.value_reference] = offset
                offset += a.size
            return [flat[at[k.value_reference] + k.index] for k in keys]

        return values

    def _setter(self, read: str, write: str) -> Callable[[Sequence[Element], Sequence], None]:
        get, set_ = getattr(self._slave, read), getattr(self._slave, write)

        def assign(keys: Sequence[Element], values: Sequence) -> None:
            arrays = self._arrays(keys)
            given = {(k.value_reference, k.index): v for k, v in zip(keys, values, strict=True)}
            partial = [a for a in arrays if any((a.value_reference, i) not in given for i in range(a.size))]
            current = {}
            if partial:
                flat = get([a.value_reference for a in partial], sum(a.size for a in partial))
                offset = 0
                for a in partial:
                    current.update({(a.value_reference, i): flat[offset + i] for i in range(a.size)})
                    offset += a.size
            whole = [given.get((a.value_reference, i), current.get((a.value_reference, i)))
                     for a in arrays for i in range(a.size)]
            set_([a.value_reference for a in arrays], whole)

        return assign

