"""World faults (issue 13): each kind happens in physics, and the robot notices it and recovers or says why not."""

from __future__ import annotations

import pytest

from meia.control.skills import PRODUCE_TRIES, SkillRunner
from meia.errors import BadInput
from meia.sim import faults as F
from meia.sim.goals import items_on_table
from meia.sim.world import CafeWorld


def test_specs_parse_and_bad_ones_are_refused():
    assert F.parse_faults(None) == {} and F.parse_faults("none") == {}
    assert F.parse_faults("default") == F.DEFAULT_RATES
    assert F.parse_faults("default,slip=0.3")["slip"] == 0.3
    assert F.parse_faults("miss=0.5,drop=0") == {"miss": 0.5}
    assert F.fault_spec(F.parse_faults("miss=0.5,slip=0.25")) == "slip=0.25,miss=0.5"
    for bad in ("slip", "slip=2", "slip=-0.1", "slip=x", "teleport=0.1", "slip=0.1,default", 3):
        with pytest.raises(BadInput):
            F.parse_faults(bad)


def test_the_fault_stream_is_seeded():
    streams = [F.WorldFaults(F.DEFAULT_RATES, seed) for seed in (1, 1, 2)]
    draws = [[s.fires("slip") for _ in range(200)] for s in streams]
    assert draws[0] == draws[1] != draws[2] and 5 < sum(draws[0]) < 40


class Scripted(F.WorldFaults):
    """A fault stream that fires the listed kinds, once each, at their first chance."""

    def __init__(self, *kinds):
        super().__init__({k: 1.0 for k in kinds})
        self.pending = list(kinds)

    def fires(self, kind):
        if kind in self.pending:
            self.pending.remove(kind)
            return True
        return False


@pytest.fixture()
def cafe(memory_copy):
    worlds = []

    def make(*kinds):
        w = CafeWorld(0)
        w.faults = Scripted(*kinds)
        worlds.append(w)
        return w, SkillRunner(w.robot_io(), memory_copy)

    yield make
    for w in worlds:
        w.close()


def test_out_of_stock_slip_and_a_missed_press_are_noticed_and_retried(cafe):
    w, sr = cafe("stock", "slip")
    assert sr.run("move_to", {"target": "coffee_machine"}).ok
    res = sr.run("make_coffee", {})
    assert res.ok, res.reason
    assert [e["kind"] for e in w.faults.log] == ["stock", "slip"]  # both happened ...
    assert w.held is not None and w.objects[w.held].attrs["item"] == "coffee"  # ... and the robot holds a coffee
    assert F.STOCK_OUT_PRESSES < PRODUCE_TRIES

    w, sr = cafe("miss")
    assert sr.run("move_to", {"target": "light_switch"}).ok
    res = sr.run("control_lights", {"state": "off"})
    assert res.ok and w.devices.lights == "off" and [e["kind"] for e in w.faults.log] == ["miss"]


def test_a_passer_by_in_the_way_is_driven_around_and_walks_on(cafe):
    w, sr = cafe("block")
    res = sr.run("move_to", {"target": "table_7"})
    assert res.ok, res.reason
    assert [e["kind"] for e in w.faults.log] == ["block"]
    assert sr.robot.contacts, "the bumper touched the passer-by"
    assert not [o for o in w.objects.values() if o.kind == "guest"]  # gone after the drive


def test_an_item_dropped_on_the_way_is_noticed_when_serving(cafe):
    w, sr = cafe("drop")
    assert sr.run("move_to", {"target": "coffee_machine"}).ok and sr.run("make_coffee", {}).ok
    cup = w.held
    assert sr.run("move_to", {"target": "table_3"}).ok
    assert w.held is None and [e["kind"] for e in w.faults.log] == ["drop"]
    assert w.position(cup)[2] < 0.2  # on the floor
    res = sr.run("place", {"target": "table_3"})
    assert not res.ok and "not holding" in res.reason and cup not in items_on_table(w, "table_3")
