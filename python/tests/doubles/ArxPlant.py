from npc_double import Double

from npc_fmu.config import PlantConfig
from npc_fmu.reference import Plant


class ArxPlant(Double):
    def build(self, v):
        return Plant(PlantConfig(self.array("A"), self.array("B"), v["delay"], self.array("y0"),
                                 v["noiseStd"], v["seed"]))

    def evaluate(self, plant, t, v):
        y = plant.output(t)
        plant.apply(t, v["u"])
        return {"y": y}
