"""GuestSightings: guests located from the head camera's segmentation and depth, seated or standing, and which
tables the robot has looked at; checked against the simulator's guests (`meia.sim.guests`, truth for the test)."""

from __future__ import annotations

import math

import pytest

from meia.agent.seating import look_around
from meia.perception.guests import GuestSightings
from meia.sim import guests as G
from meia.sim.world import CafeWorld


def centres(world) -> dict:
    return {t: tuple(spec.center) for t, spec in world.tables.items()}


@pytest.fixture(scope="module")
def cafe():
    """Guests at table_2 (2), table_6 (1), table_9 (3); a group of 3 standing at the door; the robot's look-around."""
    w = CafeWorld(0)
    seated = {}
    for table, n in (("table_2", 2), ("table_6", 1), ("table_9", 3)):
        g = G.arrive(w, n, "student")
        G.seat(w, g, table)
        seated[table] = list(g.guests)
    door = G.arrive(w, 3, "family")
    robot = w.robot_io()
    robot.turn_to(math.pi / 2 - 0.3)
    sightings = GuestSightings(centres(w))
    views = look_around(robot, sightings)
    yield w, sightings, seated, door, views
    w.close()


def test_seated_guests_are_located_and_told_from_standing_ones(cafe):
    w, sightings, seated, door, views = cafe
    assert views == 18 and sightings.frames == 18
    truth = dict((n, (x, y)) for n, x, y in G.positions(w))
    seen = {n: (x, y) for n, x, y in sightings.positions()}
    for name in [g for gs in seated.values() for g in gs]:
        assert name in seen, f"{name} was not seen"
        assert math.dist(seen[name], truth[name]) < 0.35, (name, seen[name], truth[name])
        assert sightings.guests[name].seated
    standing = [n for n in door.guests if n in sightings.guests]
    assert standing, "no guest of the group at the door was seen"
    assert not any(sightings.guests[n].seated for n in standing)


def test_table_occupancy_counts_seated_guests_and_says_none_for_tables_not_looked_at(cafe):
    w, sightings, seated, door, _ = cafe
    occ = sightings.table_occupancy(centres(w))
    for table, names in seated.items():
        assert 1 <= occ[table] <= len(names), (table, occ[table])
    free_seen = [t for t, n in occ.items() if n == 0]
    assert free_seen, occ
    assert all(not G.occupied(w)[t] for t in free_seen)  # a table seen free has nobody at it
    # the group being led is never counted, and standing guests occupy nothing
    assert sightings.table_occupancy(centres(w), exclude=seated["table_2"])["table_2"] == 0
    assert sum(n or 0 for n in occ.values()) == sum(1 for s in sightings.guests.values() if s.seated)


def test_a_robot_facing_the_wall_has_looked_at_no_table():
    with CafeWorld(0) as w:
        g = G.arrive(w, 2, "student")
        G.seat(w, g, "table_1")
        robot = w.robot_io()
        robot.turn_to(-math.pi / 2)  # the south wall, right in front
        s = GuestSightings(centres(w))
        look_around(robot, s, headings=[-math.pi / 2], yaws=(0.0,), pitches=(0.0,))
        assert s.table_occupancy(centres(w)) == {t: None for t in w.tables}
        assert s.positions() == []


def test_a_guest_who_left_is_forgotten_when_the_spot_is_seen_again():
    with CafeWorld(0) as w:
        g = G.arrive(w, 2, "student")
        G.seat(w, g, "table_1")
        robot = w.robot_io()
        robot.turn_to(math.atan2(3.0 - 1.0, 4.5 - 2.0))
        s = GuestSightings(centres(w))
        s.update(robot.observe("head"), robot.label)
        assert sorted(n for n, _, _ in s.positions()) == sorted(g.guests)
        assert s.table_occupancy(centres(w))["table_1"] == 2
        G.leave(w, g)
        s.update(robot.observe("head"), robot.label)
        assert s.positions() == [] and s.table_occupancy(centres(w))["table_1"] == 0


def test_views_without_segmentation_or_guests_change_nothing():
    with CafeWorld(0) as w:
        robot = w.robot_io()
        s = GuestSightings(centres(w))
        assert s.update(robot.observe("chest"), robot.label) == []
        assert s.frames == 0
        s.update(robot.observe("head"), robot.label)
        assert s.positions() == [] and s.frames == 1


def test_a_guest_seen_standing_who_then_sits_down_is_seen_seated_at_the_table():
    with CafeWorld(0) as w:
        g = G.arrive(w, 1, "student")
        robot = w.robot_io()
        robot.turn_to(-math.pi / 2)  # the group stands just inside the door, behind the robot's start
        robot.set_joints({"neck_pitch": -0.1})
        s = GuestSightings(centres(w))
        s.update(robot.observe("head"), robot.label)
        name = g.guests[0]
        assert name in s.guests and not s.guests[name].seated
        G.seat(w, g, "table_1")  # the same name, now on a chair of table_1, lower
        robot.turn_to(math.atan2(3.0 - 1.0, 4.5 - 2.0))
        robot.set_joints({"neck_pitch": 0.0})
        s.update(robot.observe("head"), robot.label)
        assert s.guests[name].seated and s.table_occupancy(centres(w))["table_1"] == 1, s.to_dict()
