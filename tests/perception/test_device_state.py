"""Device states read from rendered camera pixels, scored against the simulator's truth.

The robot is placed where it stands at the AC panel (a spot within reach of the panel, facing it,
the head aimed at the display); the readers see only the observation and the semantic sensor.
"""

from __future__ import annotations

import math
import os
import random

import numpy as np
import pytest

from meia.errors import BadInput
from meia.eval.subtasks import look_at_panel, panel_pose  # the sub-task benchmark's own trial set-up
from meia.perception.device_state import (
    ACReading, read_ac_panel, read_ac_power, read_curtains, read_lights, rectify,
)
from meia.sim.devices import AC_DISPLAY_TEXTURE, AC_MODES, ACState, ac_display_image

SKILL_POSE = (19.625, 6.075, 0.518)  # where move_to ac_panel put the robot after exploring the default cafe


@pytest.fixture(scope="module")
def cafe():
    from meia.sim.world import CafeWorld

    w = CafeWorld(0)
    yield w
    w.close()


def random_states(n: int, seed: int):
    rng = random.Random(seed)
    for k in range(n):
        yield {"power": "on" if rng.random() < 0.75 else "off", "temperature": rng.randint(16, 30),
               "mode": rng.choice(AC_MODES), "lights": "on" if k % 2 == 0 else "off",
               "pose": SKILL_POSE if k % 5 == 0 else panel_pose(rng)}


def truth_of(ac) -> tuple:
    return (ac.power, ac.temperature, ac.mode) if ac.power == "on" else ("off", None, None)


def test_ac_display_read_from_pixels_over_50_random_states(cafe):
    w = cafe
    hits = {"on": [], "off": []}
    for s in random_states(50, seed=7):
        w.devices.set_lights(s["lights"])
        w.devices.set_ac(power=s["power"], temperature=s["temperature"], mode=s["mode"])
        look_at_panel(w, s["pose"])
        reading = read_ac_panel(w.robot.observe("head"), w.describe_id)
        got = None if reading is None else (reading.power, reading.temperature, reading.mode)
        hits[s["lights"]].append(got == truth_of(w.devices.ac))  # scored against the simulator's truth
    acc = sum(map(sum, hits.values())) / 50
    by_lights = {k: sum(v) / len(v) for k, v in hits.items()}
    print(f"AC display reading accuracy {acc:.2f}; by lights {by_lights}")
    assert acc >= 0.96, by_lights
    assert min(by_lights.values()) >= 0.9, by_lights


def test_a_dark_display_is_off_with_the_lights_on_or_off(cafe):
    w = cafe
    w.devices.set_ac(power="off")
    for lights in ("on", "off"):
        w.devices.set_lights(lights)
        look_at_panel(w, SKILL_POSE)
        obs = w.robot.observe("head")
        reading = read_ac_panel(obs, w.describe_id)
        assert reading is not None and reading.power == "off" and reading.temperature is None, lights
        assert reading.confidence > 0.3 and read_ac_power(obs, w.describe_id) == "off"
    w.devices.set_ac(power="on", temperature=27, mode="heat")
    reading = read_ac_panel(w.robot.observe("head"), w.describe_id)
    assert isinstance(reading, ACReading) and reading.to_dict()["temperature"] == 27 and reading.confidence > 0.5


def test_no_reading_when_the_display_is_not_well_in_view(cafe):
    w = cafe
    w.devices.set_lights("on")
    w.devices.set_ac(power="on", temperature=22, mode="cool")
    w.robot.set_base_pose(19.3, 6.4, math.pi)  # back to the panel
    assert read_ac_panel(w.robot.observe("head"), w.describe_id) is None
    look_at_panel(w, (19.3, 6.4, 0.0))
    w.robot.set_joint_positions({"neck_yaw": 0.62})  # the display at the image's edge, cut by it
    obs = w.robot.observe("head")
    ids = obs.segmentation == w.objects["ac_display"].id
    assert ids.any() and (ids[:, 0].any() or ids[:, -1].any())
    assert read_ac_panel(obs, w.describe_id) is None
    assert read_ac_power(obs, w.describe_id) == "on"  # the power can still be told
    look_at_panel(w, (15.0, 6.4, 0.0))  # far away: too few pixels
    assert read_ac_panel(w.robot.observe("head"), w.describe_id) is None
    with pytest.raises(BadInput):
        read_ac_panel(w.robot.observe("chest"), w.describe_id)  # no segmentation on the chest camera
    with pytest.raises(BadInput):
        read_ac_panel("not an observation", w.describe_id)


def test_the_face_image_reads_back_exactly_through_the_rectifier():
    from meia.perception.device_state import _read_face

    w, h = AC_DISPLAY_TEXTURE
    corners = np.array([[0, 0], [w, 0], [w, h], [0, h]], dtype=float)
    for t in (16, 19, 23, 28, 30):
        for mode in AC_MODES:
            face = rectify(np.asarray(ac_display_image(ACState("on", t, mode))), corners)
            r = _read_face(face, w * h, 1.0)
            assert (r.temperature, r.mode) == (t, mode) and r.confidence > 0.9


def test_display_textures_are_made_once_per_state_and_removed_on_close():
    from meia.sim.world import CafeWorld

    w = CafeWorld(0)
    d = w.devices
    d.set_ac(power="on", temperature=20, mode="cool")
    first = d._ac_texture()
    d.set_ac(temperature=21)
    d.set_ac(temperature=20)
    assert d._ac_texture() == first and len(d._ac_textures) == 3  # the 24/cool of the start, 20, 21
    d.set_ac(power="off")
    d.set_ac(temperature=25)  # off: the same dark face whatever the set-point
    assert len(d._ac_textures) == 4
    folder = d._texdir.name
    assert os.path.isdir(folder)
    w.close()
    assert not os.path.exists(folder)


def free_poses(w, n: int, seed: int):
    blocked, frame = w.nav_grid()
    rng = random.Random(seed)
    out = []
    while len(out) < n:
        x, y = rng.uniform(1.0, 19.0), rng.uniform(1.0, 13.0)
        r, c = frame.to_cell(x, y)
        if not blocked[r, c]:
            out.append((x, y, rng.uniform(-math.pi, math.pi), rng.choice([0.0, 0.25, 0.55])))
    return out


def test_lights_are_read_from_the_images(cafe):
    w = cafe
    answers = {"head+labels": [], "head": [], "chest": []}
    for k, (x, y, yaw, pitch) in enumerate(free_poses(w, 10, seed=11)):
        w.robot.set_base_pose(x, y, yaw)
        w.robot.set_joint_positions({"neck_yaw": 0.0, "neck_pitch": pitch})
        w.devices.set_curtains("closed" if k % 2 else "open")
        for lights in ("on", "off"):
            w.devices.set_lights(lights)
            head, chest = w.robot.observe("head"), w.robot.observe("chest")
            answers["head+labels"].append((read_lights(head, w.describe_id), w.devices.lights))
            answers["head"].append((read_lights(head), w.devices.lights))
            answers["chest"].append((read_lights(chest), w.devices.lights))
    for kind, pairs in answers.items():
        wrong = [p for p in pairs if p[0] is not None and p[0] != p[1]]
        unsure = [p for p in pairs if p[0] is None]
        assert not wrong and len(unsure) <= 2, (kind, wrong, unsure)


WINDOWS = ((6.0, 0.0), (10.0, 0.0), (14.0, 0.0), (18.0, 0.0), (20.0, 3.5), (20.0, 10.5))


def test_curtains_are_read_from_panels_windows_and_depth(cafe):
    w = cafe
    w.robot.set_joint_positions({"neck_yaw": 0.0, "neck_pitch": 0.0})
    blocked, frame = w.nav_grid()
    rng = random.Random(5)
    results = []
    while len(results) < 24:
        wx, wy = rng.choice(WINDOWS)
        x, y = rng.uniform(1.0, 19.0), rng.uniform(1.0, 13.0)
        r, c = frame.to_cell(x, y)
        if blocked[r, c] or not 1.5 < math.hypot(wx - x, wy - y) < 7.0:
            continue
        w.robot.set_base_pose(x, y, math.atan2(wy - y, wx - x) + rng.uniform(-0.3, 0.3))
        state = "closed" if len(results) % 2 else "open"
        w.devices.set_curtains(state)
        w.devices.set_lights(rng.choice(["on", "off"]))
        results.append((read_curtains(w.robot.observe("head"), w.describe_id), state))
    wrong = [p for p in results if p[0] is not None and p[0] != p[1]]
    unsure = [p for p in results if p[0] is None]
    assert not wrong and len(unsure) <= 3, (wrong, unsure)
    w.devices.set_curtains("open")
