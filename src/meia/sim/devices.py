"""Interactive devices of the cafe: lights, curtains, air conditioner, dispensers.

Each device keeps its state and shows it: the lights change how every camera image
is lit and the colour of the lamps; curtain panels slide over or off the windows;
the AC's panel display shows the set temperature in digits and the mode as a word
on a background whose colour follows the temperature (dark and blank when the unit is
off), and the unit's status strip changes colour; dispensers make a new, graspable item
appear.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

from meia.common.ac_display import (  # the panel's design, shared with the robot's reader
    AC_BUTTON_NAMES, AC_DISPLAY_FONT_PX, AC_DISPLAY_LAYOUT, AC_DISPLAY_STROKE_PX, AC_DISPLAY_TEXTURE, AC_MODE_WORDS,
    AC_MODES, AC_TEXT_RGB, display_font, draw_centred,
)

from meia.errors import BadInput
from meia.sim.layout import cyl, box, curtain_offsets

LIGHTING = {
    "on": {"lightDirection": [0.3, 0.4, 1.0], "lightColor": [1.0, 1.0, 0.95], "lightAmbientCoeff": 0.62,
           "lightDiffuseCoeff": 0.45, "lightSpecularCoeff": 0.05},
    "off": {"lightDirection": [0.3, 0.4, 1.0], "lightColor": [0.75, 0.75, 0.85], "lightAmbientCoeff": 0.2,
            "lightDiffuseCoeff": 0.16, "lightSpecularCoeff": 0.0},
}
LAMP_ON = (1.0, 0.95, 0.6, 1.0)
LAMP_OFF = (0.35, 0.35, 0.33, 1.0)

AC_MIN, AC_MAX = 16, 30
ITEM_PARTS = {
    "coffee": lambda: [cyl(0.085, 0.1, (0, 0, 0.05), (0.95, 0.95, 0.92, 1)), cyl(0.07, 0.01, (0, 0, 0.1), (0.3, 0.17, 0.08, 1))],
    "water": lambda: [cyl(0.075, 0.12, (0, 0, 0.06), (0.6, 0.8, 0.95, 1))],
    "milk": lambda: [cyl(0.075, 0.14, (0, 0, 0.07), (0.98, 0.98, 0.96, 1))],
    "bread": lambda: [box((0.18, 0.1, 0.07), (0, 0, 0.035), (0.85, 0.6, 0.3, 1))],
}
ITEMS = tuple(ITEM_PARTS)
DISPENSERS = {"coffee_machine": "coffee", "kettle": "water", "milk_station": "milk", "bread_cabinet": "bread"}


@dataclass
class ACState:
    power: str = "on"
    temperature: int = 24
    mode: str = "cool"

    def as_dict(self) -> dict:
        return {"power": self.power, "temperature": self.temperature, "mode": self.mode}


def ac_colour(state: ACState) -> tuple:
    if state.power == "off":
        return (0.08, 0.08, 0.08, 1.0)
    t = (state.temperature - AC_MIN) / (AC_MAX - AC_MIN)
    return (0.15 + 0.8 * t, 0.35, 0.95 - 0.8 * t, 1.0)


def ac_display_image(state: ACState):
    """The AC display's face as a PIL RGB image (`AC_DISPLAY_TEXTURE`), read left to right.

    On: the set temperature in two large digits and the mode word, white on the temperature
    colour. Off: dark and blank.
    """
    from PIL import Image, ImageDraw  # noqa: PLC0415

    bg = tuple(int(round(255 * c)) for c in ac_colour(state)[:3])
    img = Image.new("RGB", AC_DISPLAY_TEXTURE, bg)
    if state.power == "on":
        draw = ImageDraw.Draw(img)
        digits = f"{int(state.temperature):02d}"
        for field, text in (("tens", digits[0]), ("units", digits[1]), ("mode", AC_MODE_WORDS[state.mode])):
            draw_centred(draw, text, AC_DISPLAY_LAYOUT[field], AC_DISPLAY_FONT_PX[field], AC_DISPLAY_STROKE_PX[field])
    return img


def _box_texture(face, fill):
    """A texture that shows image `face` upright on the -x side of a PyBullet box.

    PyBullet maps a cube-cross atlas onto its boxes (checked by rendering with a UV-coded
    texture): the -x face shows the block u in [1/2, 3/4], v in [3/4, 1] of the image, mirrored
    left to right. The texture is four times the face's size each way, `fill` elsewhere.
    """
    from PIL import Image  # noqa: PLC0415

    w, h = face.size
    tex = Image.new("RGB", (4 * w, 4 * h), fill)
    tex.paste(face.transpose(Image.Transpose.FLIP_LEFT_RIGHT), (2 * w, 3 * h))
    return tex


class Devices:
    """The device states of one `CafeWorld` and the changes they make to it."""

    def __init__(self, world):
        self.world = world
        self.lights = "on"
        self.curtains = "open"
        self.ac = ACState()
        self.dispensed: dict[str, int] = {k: 0 for k in ITEMS}
        self._texdir: tempfile.TemporaryDirectory | None = None
        self._ac_textures: dict[tuple, int] = {}

    # ------------------------------------------------------------------ lights
    def set_lights(self, state: str) -> None:
        if state not in LIGHTING:
            raise BadInput(f"bad lights state {state!r}; use 'on' or 'off'")
        self.lights = state
        colour = LAMP_ON if state == "on" else LAMP_OFF
        for obj in self.world.objects.values():
            if obj.attrs.get("light"):
                self.world.client.changeVisualShape(obj.body, -1, rgbaColor=list(colour))

    def lighting(self) -> dict:
        return LIGHTING[self.lights]

    # ------------------------------------------------------------------ curtains
    def set_curtains(self, state: str) -> None:
        if state not in ("open", "closed"):
            raise BadInput(f"bad curtains state {state!r}; use 'open' or 'closed'")
        self.curtains = state
        offsets = curtain_offsets(state)
        for obj in self.world.objects.values():
            if obj.category == "decor" and "window" in obj.attrs:
                cx, cy = obj.attrs["center"]
                off = offsets[obj.attrs["side"]]
                pos = (cx + off, cy + 0.1, 0) if obj.attrs["axis"] == "x" else (cx - 0.1, cy + off, 0)
                self.world.client.resetBasePositionAndOrientation(obj.body, pos, [0, 0, 0, 1])

    def curtains_cover_windows(self) -> float:
        """Share of the window width covered by curtain panels, from their positions."""
        covered, total = 0.0, 0.0
        for obj in self.world.objects.values():
            if obj.category == "decor" and "window" in obj.attrs:
                pos = self.world.position(obj.name)
                cx, cy = obj.attrs["center"]
                along = pos[0] - cx if obj.attrs["axis"] == "x" else pos[1] - cy
                # panel is 1 m wide, window 2 m: overlap of [along-0.5, along+0.5] with [-1, 1]
                covered += max(0.0, min(1.0, along + 0.5) - max(-1.0, along - 0.5))
                total += 1.0
        return covered / total if total else 0.0

    # ------------------------------------------------------------------ air conditioner
    def set_ac(self, power: str | None = None, temperature: int | None = None, mode: str | None = None) -> None:
        if power is not None:
            if power not in ("on", "off"):
                raise BadInput(f"bad ac power {power!r}; use 'on' or 'off'")
            self.ac.power = power
        if temperature is not None:
            if isinstance(temperature, bool) or not isinstance(temperature, (int, float)) or not AC_MIN <= temperature <= AC_MAX:
                raise BadInput(f"bad ac temperature {temperature!r}; use a number in [{AC_MIN}, {AC_MAX}]")
            self.ac.temperature = int(round(temperature))
        if mode is not None:
            if mode not in AC_MODES:
                raise BadInput(f"bad ac mode {mode!r}; use one of {', '.join(AC_MODES)}")
            self.ac.mode = mode
        self._show_ac()

    def press(self, button: str) -> ACState:
        """Press an AC panel button by its object name (``ac_button_power`` ...)."""
        ac = self.ac
        if button not in AC_BUTTON_NAMES:
            raise BadInput(f"{button!r} is not an AC panel button; buttons are {', '.join(AC_BUTTON_NAMES)}")
        if button == "ac_button_power":
            ac.power = "off" if ac.power == "on" else "on"
        elif ac.power == "off":
            pass  # the other buttons do nothing while the unit is off
        elif button == "ac_button_temp_up":
            ac.temperature = min(AC_MAX, ac.temperature + 1)
        elif button == "ac_button_temp_down":
            ac.temperature = max(AC_MIN, ac.temperature - 1)
        else:
            ac.mode = AC_MODES[(AC_MODES.index(ac.mode) + 1) % len(AC_MODES)]
        self._show_ac()
        return ac

    def _show_ac(self) -> None:
        client = self.world.client
        if "ac_unit" in self.world.objects:
            client.changeVisualShape(self.world.objects["ac_unit"].body, -1, rgbaColor=list(ac_colour(self.ac)))
        if "ac_display" in self.world.objects:
            tex = self._ac_texture()
            client.changeVisualShape(self.world.objects["ac_display"].body, -1, textureUniqueId=tex,
                                     rgbaColor=[1, 1, 1, 1])

    def _ac_texture(self) -> int:
        """The PyBullet texture showing the current AC state, made once per (power, temperature, mode)."""
        ac = self.ac
        key = ("off",) if ac.power == "off" else ("on", int(ac.temperature), ac.mode)
        if key not in self._ac_textures:
            if self._texdir is None:
                self._texdir = tempfile.TemporaryDirectory(prefix="meia-ac-display-")
            path = Path(self._texdir.name) / ("ac_" + "_".join(str(k) for k in key) + ".png")
            _box_texture(ac_display_image(ac), tuple(int(round(255 * c)) for c in ac_colour(ac)[:3])).save(path)
            self._ac_textures[key] = self.world.client.loadTexture(str(path))
        return self._ac_textures[key]

    def close(self) -> None:
        """Remove the display textures' files."""
        if self._texdir is not None:
            self._texdir.cleanup()
            self._texdir = None
        self._ac_textures = {}

    # ------------------------------------------------------------------ dispensers
    def dispense(self, station: str) -> str:
        """Make the station's item appear at its outlet; returns the new item's name."""
        if station not in DISPENSERS:
            raise BadInput(f"{station!r} dispenses nothing; dispensers are {', '.join(DISPENSERS)}")
        kind = DISPENSERS[station]
        self.dispensed[kind] += 1
        spec = self.world.objects[station].attrs
        pos = spec["dispense"]
        name = f"{kind}_{self.dispensed[kind]}"
        while name in self.world.objects:
            self.dispensed[kind] += 1
            name = f"{kind}_{self.dispensed[kind]}"
        self.world.spawn(name, "item", ITEM_PARTS[kind](), pos, mass=0.25, kind="item", item=kind)
        return name

    def state(self) -> dict:
        return {"lights": self.lights, "curtains": self.curtains, "ac": self.ac.as_dict()}
