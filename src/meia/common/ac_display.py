"""The AC panel's display design: what it shows where, in which font (PIL's default).

Shared by the simulator, which draws the display, and the robot's reader
(`meia.perception.device_state`), which knows the panel's design as a person knows a font;
no state lives here.
"""

from __future__ import annotations

from functools import lru_cache

AC_MODES = ("cool", "heat", "fan")
AC_BUTTON_NAMES = ("ac_button_power", "ac_button_temp_up", "ac_button_temp_down", "ac_button_mode")

AC_DISPLAY_TEXTURE = (200, 80)
"""Size (width, height) in pixels of the AC display's face as a reader sees it (the face is 0.2 m x 0.08 m)."""
AC_DISPLAY_LAYOUT = {
    # field: (left, top, right, bottom) in pixels of the face image; the text's ink is centred in its box
    "tens": (5, 3, 55, 77), "units": (55, 3, 105, 77), "mode": (110, 22, 196, 58),
}
"""Where the display draws its fields: the set temperature's two digits and the mode word."""
AC_DISPLAY_FONT_PX = {"tens": 77, "units": 77, "mode": 29}
"""Sizes of PIL's default font (`ImageFont.load_default(size)`) for each field."""
AC_DISPLAY_STROKE_PX = {"tens": 3, "units": 3, "mode": 1}
"""Stroke widths that make the thin default font bold enough to read from the robot's head camera."""
AC_MODE_WORDS = {"cool": "COOL", "heat": "HEAT", "fan": "FAN"}
AC_TEXT_RGB = (250, 250, 245)


@lru_cache(maxsize=8)
def display_font(size: int):
    """PIL's default font at `size` pixels (the font of the AC display and of its readers)."""
    from PIL import ImageFont  # noqa: PLC0415

    return ImageFont.load_default(size=size)


def draw_centred(draw, text: str, box: tuple, size: int, stroke: int = 0, fill=AC_TEXT_RGB) -> None:
    """Draw `text` in PIL's default font (bolded by `stroke` pixels) with its ink box centred in `box`.

    `box` is (left, top, right, bottom) in pixels.
    """
    font = display_font(size)
    x0, y0, x1, y1 = font.getbbox(text, stroke_width=stroke)
    cx, cy = (box[0] + box[2]) / 2, (box[1] + box[3]) / 2
    draw.text((round(cx - (x0 + x1) / 2), round(cy - (y0 + y1) / 2)), text, font=font, fill=fill,
              stroke_width=stroke, stroke_fill=fill)
