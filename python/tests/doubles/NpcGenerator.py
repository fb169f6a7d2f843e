from npc_double import Double

from npc_fmu.config import GeneratorConfig
from npc_fmu.reference import Generator


class NpcGenerator(Double):
    def build(self, v):
        return Generator(GeneratorConfig(
            self.array("A"), self.array("B"), v["delay"], self.array("C"), self.array("D"),
            v["N"], v["feedbackDelay"], v["preview"]), self.widths())

    def evaluate(self, generator, t, v):
        stamp, u = generator.step(t, v["meas.stamp"], self.array("meas.y"), v["r"])
        return {"ctrl.stamp": stamp, **{f"ctrl.u[{i}]": x for i, x in enumerate(u)}}
