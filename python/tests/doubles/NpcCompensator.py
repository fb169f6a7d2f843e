from npc_double import Double

from npc_fmu.config import CompensatorConfig
from npc_fmu.reference import Compensator


class NpcCompensator(Double):
    def build(self, v):
        return Compensator(CompensatorConfig(v["N"], v["uDefault"], v["fallback"], v["compensate"]), self.widths())

    def evaluate(self, compensator, t, v):
        stamp, y = compensator.measure(t, v["y"])
        u, age, starved = compensator.control(t, v["ctrl.stamp"], self.array("ctrl.u"))
        return {"meas.stamp": stamp, **{f"meas.y[{j}]": x for j, x in enumerate(y)},
                "u": u, "age": age, "starved": starved}
