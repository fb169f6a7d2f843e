from npc_double import Double

from npc_fmu.config import ChannelConfig
from npc_fmu.reference import Channel


class NetworkDelay(Double):
    def build(self, v):
        return Channel(ChannelConfig(v["delayMin"], v["delayMax"], v["dropProbability"],
                                     v["seed"], v["trace"]))

    def evaluate(self, channel, t, v):
        out = channel.step(t, v["in.stamp"], self.array("in.x"))
        return {"out.stamp": out.stamp, **{f"out.x[{i}]": x for i, x in enumerate(out.x)},
                "out.arrived": out.arrived, "sent": out.sent, "delivered": out.delivered,
                "dropped": out.dropped, "superseded": out.superseded}
