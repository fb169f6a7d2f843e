"""The models' interface as the brief and issue 11 specify them, independently of
the Rust variable tables: INTERFACE, per model its variables, name -> (type,
causality); OUTPUT_DEPENDENCIES, per model the inputs each output may depend on
at the same sample (semantics.md, "Wiring"): output-name prefix -> allowed
input names, a prefix ending in "." standing for every input under it.
A model with a parameter Ts is sampled; the others run in continuous time.

test_fmus.py fails for a model in modelDescription/ without a spec here, and
for a spec of a model that is not there."""

from itertools import chain


def _indexed(name, count, kind, causality):
    return [(f"{name}[{i}]", kind, causality) for i in range(count)]


def _table(*groups):
    return {name: (kind, causality) for name, kind, causality in chain(*groups)}


_TS = [("Ts", "Real", "parameter")]
_MODEL = _indexed("A", 9, "Real", "parameter") + _indexed("B", 9, "Real", "parameter") + [
    ("delay", "Integer", "parameter")
]
_COUNTERS = [(name, "Integer", "output") for name in ("sent", "delivered", "dropped", "superseded")]

INTERFACE = {
    "ArxPlant": _table(
        _TS, _MODEL, _indexed("y0", 9, "Real", "parameter"),
        [("noiseStd", "Real", "parameter"), ("seed", "Integer", "parameter"),
         ("u", "Real", "input"), ("y", "Real", "output")],
    ),
    "NpcGenerator": _table(
        _TS, _MODEL, _indexed("C", 9, "Real", "parameter"), _indexed("D", 9, "Real", "parameter"),
        [("N", "Integer", "parameter"), ("feedbackDelay", "Integer", "parameter"),
         ("preview", "Integer", "parameter"), ("meas.stamp", "Integer", "input")],
        _indexed("meas.y", 8, "Real", "input"),
        [("r", "Real", "input"), ("ctrl.stamp", "Integer", "output")],
        _indexed("ctrl.u", 33, "Real", "output"),
    ),
    "NpcCompensator": _table(
        _TS,
        [("N", "Integer", "parameter"), ("compensate", "Boolean", "parameter"),
         ("uDefault", "Real", "parameter"), ("fallback", "Integer", "parameter"),
         ("ctrl.stamp", "Integer", "input")],
        _indexed("ctrl.u", 33, "Real", "input"),
        [("y", "Real", "input"), ("u", "Real", "output"), ("age", "Integer", "output"),
         ("starved", "Boolean", "output"), ("meas.stamp", "Integer", "output")],
        _indexed("meas.y", 8, "Real", "output"),
    ),
    "ContinuousPlant": _table(
        _indexed("num", 9, "Real", "parameter"), _indexed("den", 9, "Real", "parameter"),
        [("u", "Real", "input"), ("y", "Real", "output")],
    ),
    "NetworkDelay": _table(
        _TS,
        [("delayMin", "Integer", "parameter"), ("delayMax", "Integer", "parameter"),
         ("dropProbability", "Real", "parameter"), ("seed", "Integer", "parameter"),
         ("trace", "String", "parameter"), ("in.stamp", "Integer", "input")],
        _indexed("in.x", 33, "Real", "input"),
        [("out.stamp", "Integer", "output")],
        _indexed("out.x", 33, "Real", "output"),
        [("out.arrived", "Boolean", "output")],
        _COUNTERS,
    ),
    "SignalTable": _table(_TS, [("table", "String", "parameter"), ("y", "Real", "output")]),
}

OUTPUT_DEPENDENCIES = {
    "ArxPlant": {"y": ()},
    "ContinuousPlant": {"y": ()},
    "NpcGenerator": {"ctrl.": ("meas.", "r")},
    "NpcCompensator": {"meas.": ("y",), "u": ("ctrl.",), "age": ("ctrl.",), "starved": ("ctrl.",)},
    "NetworkDelay": {"": ("in.",)},
    "SignalTable": {"y": ()},
}
