"""The catalogue of object categories a scene can add to the cafe.

The MEIA paper's cafe has 13 built-in categories and "73 categories of objects can be
added"; this module lists the addable ones (more than 73). Each `Addable` says how to
build a simple collision/visual shape for it, where in the cafe it may be placed, and
what it is *for*: the embodied-question-answering data asks
"Is there anything in the cafe that I can use to <affordance>?", and every affordance
belongs to exactly one category, so such a question has exactly one answering category.

Conventions
-----------
* ``size`` is ``(width, depth, height)`` in metres of the object as it rests on its
  surface (x, y, z extents of its bounding box before any yaw).
* ``shape`` is the primitive used to build it: ``"box"`` (half extents = size / 2),
  ``"cylinder"`` (upright; diameter = width = depth, length = height) or ``"sphere"``
  (diameter = width = depth = height).
* ``surfaces`` names where it may be placed: ``"table"``, ``"bar"`` (the counter),
  ``"shelf"`` or ``"floor"``. Items allowed on a table, the bar or a shelf are at most
  0.6 m wide and deep and 0.6 m tall; floor-only items may be larger.
* Category names are lowercase ``snake_case`` and never reuse a name of the base cafe
  (`RESERVED_NAMES`).
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass

from meia.errors import BadInput

SURFACES = ("table", "bar", "shelf", "floor")
"""Where an addable object may be placed."""

SHAPES = ("box", "cylinder", "sphere")
"""Primitive shapes an addable object is built from."""

MAX_RAISED_EXTENT = 0.6
"""Largest width, depth or height (m) of an item allowed on a table, the bar or a shelf."""

RESERVED_NAMES = frozenset(
    {
        "table", "chair", "sofa", "shelf", "plant", "lamp", "picture", "cup", "plate",
        "fork", "knife", "spoon", "napkin", "bottle", "menu", "coaster", "wall", "window",
        "door", "bar", "curtain", "coffee_machine", "kettle", "milk_station",
        "bread_cabinet", "towel_rack", "mop_station", "ac_unit", "ac_panel",
        "light_switch", "trash_bin", "towel", "mop", "bread", "milk", "coffee", "water",
        "dirt", "spill", "garbage",
    }
)
"""Names the base cafe already uses; no addable category may take one."""


@dataclass(frozen=True)
class Addable:
    """One addable object category.

    Attributes:
        category: lowercase snake_case name, unique in the catalogue.
        size: ``(width, depth, height)`` metres, see the module docstring.
        shape: ``"box"``, ``"cylinder"`` or ``"sphere"``.
        rgba: colour, each channel in ``[0, 1]``.
        surfaces: where it may be placed, a subset of `SURFACES`.
        affordance: imperative phrase completing "something I can use to ...",
            unique across the catalogue.
        synonyms: other words people use for it (lowercase, may contain spaces).
    """

    category: str
    size: tuple[float, float, float]
    shape: str
    rgba: tuple[float, float, float, float]
    surfaces: tuple[str, ...]
    affordance: str
    synonyms: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise ValueError(f"{self.category}: shape {self.shape!r} is not one of {SHAPES}")
        if len(self.size) != 3 or any(s <= 0 for s in self.size):
            raise ValueError(f"{self.category}: size {self.size!r} must be three positive lengths")
        if len(self.rgba) != 4 or any(not 0.0 <= c <= 1.0 for c in self.rgba):
            raise ValueError(f"{self.category}: rgba {self.rgba!r} must be four values in [0, 1]")
        if not self.surfaces or any(s not in SURFACES for s in self.surfaces):
            raise ValueError(f"{self.category}: surfaces {self.surfaces!r} must be a non-empty subset of {SURFACES}")

    @property
    def name(self) -> str:
        """The category as words (``"bread_knife"`` -> ``"bread knife"``)."""
        return self.category.replace("_", " ")

    @property
    def half_extents(self) -> tuple[float, float, float]:
        """Half of `size`, as PyBullet's box shapes want it."""
        w, d, h = self.size
        return (w / 2.0, d / 2.0, h / 2.0)

    @property
    def radius(self) -> float:
        """Radius of a cylinder or sphere (half the width); for a box, half the larger footprint side."""
        return max(self.size[0], self.size[1]) / 2.0


def _a(category, size, shape, rgba, surfaces, affordance, synonyms=()):
    return Addable(category, tuple(size), shape, tuple(rgba), tuple(surfaces), affordance, tuple(synonyms))


_T, _B, _S, _F = "table", "bar", "shelf", "floor"
_TBS = (_T, _B, _S)

_ENTRIES = (
    # --- tea, coffee and the kitchen -------------------------------------------------
    _a("teapot", (0.15, 0.15, 0.15), "cylinder", (0.93, 0.93, 0.90, 1), _TBS, "brew a pot of tea", ("tea pot",)),
    _a("thermos", (0.08, 0.08, 0.28), "cylinder", (0.55, 0.57, 0.60, 1), _TBS, "keep a drink hot", ("flask", "vacuum flask")),
    _a("wine_glass", (0.08, 0.08, 0.22), "cylinder", (0.85, 0.92, 0.95, 0.5), _TBS, "drink wine", ("goblet",)),
    _a("ice_bucket", (0.20, 0.20, 0.22), "cylinder", (0.75, 0.77, 0.80, 1), (_T, _B), "chill a bottle of wine", ("wine cooler",)),
    _a("bottle_opener", (0.12, 0.04, 0.01), "box", (0.60, 0.60, 0.62, 1), _TBS, "open a beer bottle", ("opener",)),
    _a("corkscrew", (0.12, 0.05, 0.02), "box", (0.45, 0.30, 0.18, 1), _TBS, "uncork a bottle of wine", ("wine opener",)),
    _a("can_opener", (0.18, 0.05, 0.03), "box", (0.15, 0.15, 0.15, 1), _TBS, "open a tin can", ("tin opener",)),
    _a("cocktail_shaker", (0.09, 0.09, 0.25), "cylinder", (0.78, 0.80, 0.82, 1), (_B, _S), "mix a cocktail", ("shaker",)),
    _a("toaster", (0.28, 0.18, 0.20), "box", (0.80, 0.10, 0.10, 1), (_B, _S), "toast bread", ()),
    _a("blender", (0.18, 0.18, 0.40), "cylinder", (0.20, 0.20, 0.22, 1), (_B, _S), "make a smoothie", ("liquidiser", "liquidizer")),
    _a("microwave", (0.48, 0.36, 0.28), "box", (0.92, 0.92, 0.92, 1), (_B, _S), "heat up leftovers", ("microwave oven",)),
    _a("bread_knife", (0.33, 0.03, 0.02), "box", (0.72, 0.74, 0.76, 1), _TBS, "cut bread", ("serrated knife",)),
    _a("cutting_board", (0.40, 0.28, 0.02), "box", (0.72, 0.55, 0.35, 1), _TBS, "chop vegetables", ("chopping board",)),
    _a("pizza_cutter", (0.10, 0.25, 0.02), "box", (0.10, 0.10, 0.10, 1), _TBS, "slice a pizza", ("pizza wheel",)),
    _a("rolling_pin", (0.45, 0.06, 0.06), "box", (0.85, 0.70, 0.50, 1), _TBS, "roll out dough", ()),
    _a("whisk", (0.28, 0.07, 0.07), "box", (0.80, 0.80, 0.82, 1), _TBS, "beat eggs", ("egg beater",)),
    _a("spatula", (0.08, 0.30, 0.02), "box", (0.12, 0.12, 0.12, 1), _TBS, "flip pancakes", ("turner",)),
    _a("ladle", (0.10, 0.32, 0.08), "box", (0.75, 0.76, 0.78, 1), _TBS, "serve soup", ()),
    _a("ice_cream_scoop", (0.05, 0.20, 0.04), "box", (0.70, 0.72, 0.74, 1), _TBS, "scoop ice cream", ("scoop",)),
    _a("frying_pan", (0.45, 0.28, 0.06), "box", (0.15, 0.15, 0.16, 1), (_B, _S), "fry an egg", ("skillet",)),
    _a("salad_bowl", (0.25, 0.25, 0.10), "cylinder", (0.95, 0.95, 0.93, 1), _TBS, "toss a salad", ("serving bowl",)),
    _a("oven_mitt", (0.15, 0.03, 0.28), "box", (0.85, 0.25, 0.20, 1), _TBS, "hold a hot pan", ("oven glove", "pot holder")),
    _a("apron", (0.30, 0.25, 0.03), "box", (0.20, 0.25, 0.45, 1), (_B, _S), "keep my clothes clean while cooking", ()),
    _a("egg_timer", (0.06, 0.06, 0.08), "cylinder", (0.95, 0.80, 0.20, 1), _TBS, "time a boiled egg", ("kitchen timer",)),
    _a("kitchen_scale", (0.20, 0.15, 0.03), "box", (0.90, 0.90, 0.90, 1), _TBS, "weigh flour", ("scale", "scales")),
    _a("tray", (0.45, 0.32, 0.02), "box", (0.30, 0.20, 0.12, 1), _TBS, "carry several dishes at once", ("serving tray",)),
    _a("chopsticks", (0.24, 0.02, 0.01), "box", (0.60, 0.40, 0.20, 1), _TBS, "eat noodles", ()),
    _a("drinking_straws", (0.08, 0.08, 0.20), "cylinder", (0.95, 0.95, 0.95, 1), _TBS, "sip a drink through a straw", ("straws",)),
    _a("toothpick_holder", (0.04, 0.04, 0.06), "cylinder", (0.85, 0.75, 0.55, 1), _TBS, "pick food from my teeth", ("toothpicks",)),
    _a("lunch_box", (0.20, 0.15, 0.08), "box", (0.20, 0.60, 0.35, 1), _TBS, "pack a lunch", ("bento box",)),
    # --- condiments ------------------------------------------------------------------
    _a("salt_shaker", (0.04, 0.04, 0.09), "cylinder", (0.97, 0.97, 0.97, 1), _TBS, "salt my food", ("salt", "salt cellar")),
    _a("pepper_mill", (0.06, 0.06, 0.20), "cylinder", (0.35, 0.22, 0.12, 1), _TBS, "grind pepper", ("pepper grinder", "pepper")),
    _a("sugar_bowl", (0.10, 0.10, 0.08), "cylinder", (0.95, 0.95, 0.92, 1), _TBS, "sweeten my coffee", ("sugar",)),
    _a("honey_jar", (0.08, 0.08, 0.11), "cylinder", (0.90, 0.65, 0.15, 1), _TBS, "spread honey on toast", ("honey",)),
    _a("ketchup_bottle", (0.06, 0.06, 0.20), "cylinder", (0.80, 0.08, 0.08, 1), _TBS, "put ketchup on my fries", ("ketchup", "tomato sauce")),
    # --- service ---------------------------------------------------------------------
    _a("service_bell", (0.09, 0.09, 0.07), "cylinder", (0.85, 0.70, 0.25, 1), (_T, _B), "call for service", ("desk bell", "counter bell")),
    _a("tip_jar", (0.12, 0.12, 0.18), "cylinder", (0.85, 0.92, 0.95, 0.6), (_B,), "leave a tip", ()),
    _a("cash_register", (0.40, 0.40, 0.25), "box", (0.20, 0.20, 0.22, 1), (_B,), "ring up a sale", ("till",)),
    _a("card_reader", (0.08, 0.16, 0.05), "box", (0.12, 0.12, 0.14, 1), (_T, _B), "pay by card", ("card machine", "payment terminal")),
    _a("vase", (0.12, 0.12, 0.25), "cylinder", (0.35, 0.55, 0.75, 1), _TBS, "display flowers", ("flower vase",)),
    _a("candle", (0.07, 0.07, 0.12), "cylinder", (0.98, 0.95, 0.85, 1), _TBS, "set a romantic mood", ("tea light",)),
    _a("lighter", (0.025, 0.012, 0.08), "box", (0.10, 0.35, 0.80, 1), _TBS, "light a candle", ("cigarette lighter",)),
    # --- reading, writing and the office ---------------------------------------------
    _a("book", (0.15, 0.23, 0.03), "box", (0.55, 0.15, 0.15, 1), _TBS, "read a story", ("novel", "paperback")),
    _a("newspaper", (0.30, 0.40, 0.01), "box", (0.88, 0.88, 0.85, 1), _TBS, "read the news", ("daily paper",)),
    _a("magazine", (0.21, 0.28, 0.005), "box", (0.90, 0.35, 0.55, 1), _TBS, "browse the latest fashion", ("glossy",)),
    _a("dictionary", (0.16, 0.24, 0.06), "box", (0.10, 0.20, 0.45, 1), _TBS, "look up a word", ()),
    _a("map", (0.12, 0.25, 0.01), "box", (0.80, 0.85, 0.65, 1), _TBS, "find my way around town", ("city map", "street map")),
    _a("globe", (0.30, 0.30, 0.30), "sphere", (0.20, 0.45, 0.75, 1), _TBS, "point to a country", ("world globe",)),
    _a("notebook", (0.15, 0.21, 0.01), "box", (0.15, 0.15, 0.15, 1), _TBS, "take notes", ("notepad", "jotter")),
    _a("pen", (0.14, 0.012, 0.012), "box", (0.05, 0.10, 0.50, 1), _TBS, "sign my name", ("ballpoint", "biro")),
    _a("eraser", (0.05, 0.02, 0.01), "box", (0.95, 0.60, 0.65, 1), _TBS, "rub out a pencil mark", ("rubber",)),
    _a("ruler", (0.30, 0.03, 0.003), "box", (0.92, 0.88, 0.40, 1), _TBS, "draw a straight line", ()),
    _a("crayons", (0.10, 0.08, 0.015), "box", (0.95, 0.75, 0.10, 1), _TBS, "colour in a drawing", ("crayon",)),
    _a("sticky_notes", (0.076, 0.076, 0.02), "box", (1.00, 0.95, 0.35, 1), _TBS, "leave a reminder", ("post-it notes", "post-its")),
    _a("envelope", (0.22, 0.11, 0.005), "box", (0.96, 0.93, 0.85, 1), _TBS, "mail a letter", ()),
    _a("stapler", (0.15, 0.04, 0.06), "box", (0.20, 0.20, 0.22, 1), _TBS, "staple papers together", ()),
    _a("scissors", (0.20, 0.08, 0.01), "box", (0.80, 0.15, 0.15, 1), _TBS, "cut paper", ("shears",)),
    _a("tape", (0.08, 0.08, 0.03), "cylinder", (0.90, 0.88, 0.80, 0.8), _TBS, "seal a parcel", ("sticky tape", "adhesive tape")),
    _a("calculator", (0.08, 0.15, 0.015), "box", (0.18, 0.18, 0.20, 1), _TBS, "do some arithmetic", ("adding machine",)),
    _a("magnifying_glass", (0.10, 0.25, 0.02), "box", (0.15, 0.12, 0.10, 1), _TBS, "read small print", ("magnifier", "loupe")),
    _a("calendar", (0.30, 0.05, 0.25), "box", (0.95, 0.95, 0.95, 1), _TBS, "check today's date", ("desk calendar",)),
    _a("alarm_clock", (0.12, 0.06, 0.12), "box", (0.85, 0.20, 0.20, 1), _TBS, "wake up on time", ("clock",)),
    _a("printer", (0.40, 0.30, 0.20), "box", (0.25, 0.25, 0.27, 1), (_B, _S, _F), "print a document", ()),
    # --- electronics -----------------------------------------------------------------
    _a("laptop", (0.33, 0.23, 0.02), "box", (0.55, 0.56, 0.58, 1), _TBS, "browse the internet", ("notebook computer", "laptop computer")),
    _a("tablet", (0.25, 0.17, 0.01), "box", (0.10, 0.10, 0.11, 1), _TBS, "watch a video", ("ipad",)),
    _a("camera", (0.13, 0.08, 0.10), "box", (0.08, 0.08, 0.08, 1), _TBS, "take photos", ("digital camera",)),
    _a("binoculars", (0.12, 0.11, 0.05), "box", (0.15, 0.15, 0.12, 1), _TBS, "watch birds far away", ("field glasses",)),
    _a("headphones", (0.18, 0.08, 0.20), "box", (0.05, 0.05, 0.05, 1), _TBS, "listen to music without disturbing others", ("headset", "earphones")),
    _a("speaker", (0.20, 0.10, 0.10), "box", (0.15, 0.30, 0.55, 1), _TBS, "play a playlist out loud", ("bluetooth speaker",)),
    _a("radio", (0.25, 0.10, 0.15), "box", (0.55, 0.35, 0.20, 1), _TBS, "hear the weather forecast", ("transistor radio",)),
    _a("microphone", (0.05, 0.05, 0.20), "cylinder", (0.10, 0.10, 0.10, 1), _TBS, "sing karaoke", ("mic",)),
    _a("remote_control", (0.05, 0.18, 0.02), "box", (0.12, 0.12, 0.12, 1), _TBS, "change the tv channel", ("remote", "tv remote")),
    _a("phone_charger", (0.05, 0.03, 0.03), "box", (0.97, 0.97, 0.97, 1), _TBS, "charge my phone", ("charger", "usb charger")),
    _a("batteries", (0.06, 0.04, 0.02), "box", (0.20, 0.50, 0.25, 1), _TBS, "power a small gadget", ("battery", "aa batteries")),
    _a("extension_cord", (0.25, 0.08, 0.05), "box", (0.95, 0.95, 0.95, 1), (_S, _F), "plug in more devices", ("power strip", "extension lead")),
    _a("flashlight", (0.04, 0.04, 0.18), "cylinder", (0.15, 0.15, 0.15, 1), _TBS, "see in the dark", ("torch",)),
    _a("fan", (0.30, 0.20, 0.40), "box", (0.92, 0.92, 0.92, 1), (_T, _F), "cool down on a hot day", ("electric fan", "desk fan")),
    _a("hair_dryer", (0.25, 0.10, 0.25), "box", (0.30, 0.30, 0.32, 1), (_S,), "dry my hair", ("hairdryer", "blow dryer")),
    # --- games, music and play -------------------------------------------------------
    _a("board_game", (0.40, 0.40, 0.07), "box", (0.20, 0.40, 0.70, 1), _TBS, "play a game with friends", ("tabletop game",)),
    _a("chess_set", (0.35, 0.35, 0.05), "box", (0.30, 0.20, 0.12, 1), _TBS, "play chess", ("chessboard", "chess board")),
    _a("jigsaw_puzzle", (0.35, 0.25, 0.06), "box", (0.35, 0.65, 0.40, 1), _TBS, "do a jigsaw puzzle", ("jigsaw",)),
    _a("playing_cards", (0.07, 0.09, 0.02), "box", (0.90, 0.15, 0.15, 1), _TBS, "play poker", ("deck of cards", "cards")),
    _a("dice", (0.02, 0.02, 0.02), "box", (0.98, 0.98, 0.98, 1), _TBS, "roll a random number", ("die",)),
    _a("rubiks_cube", (0.057, 0.057, 0.057), "box", (0.90, 0.10, 0.10, 1), _TBS, "solve a puzzle cube", ("puzzle cube", "magic cube")),
    _a("guitar", (0.38, 0.10, 1.00), "box", (0.65, 0.40, 0.18, 1), (_F,), "play music", ("acoustic guitar",)),
    _a("toy_car", (0.12, 0.06, 0.05), "box", (0.10, 0.45, 0.85, 1), _TBS, "keep a toddler busy", ("toy vehicle",)),
    _a("teddy_bear", (0.25, 0.20, 0.35), "box", (0.60, 0.40, 0.22, 1), _TBS, "hug something soft", ("teddy", "stuffed bear")),
    _a("piggy_bank", (0.15, 0.10, 0.12), "box", (0.95, 0.65, 0.75, 1), _TBS, "save coins", ("money box",)),
    _a("fishbowl", (0.25, 0.25, 0.25), "sphere", (0.75, 0.88, 0.95, 0.4), _TBS, "keep a goldfish", ("goldfish bowl",)),
    # --- sport and the outdoors ------------------------------------------------------
    _a("basketball", (0.24, 0.24, 0.24), "sphere", (0.90, 0.45, 0.10, 1), (_F,), "shoot hoops", ()),
    _a("football", (0.22, 0.22, 0.22), "sphere", (0.97, 0.97, 0.97, 1), (_F,), "kick a ball around", ("soccer ball",)),
    _a("frisbee", (0.27, 0.27, 0.03), "cylinder", (0.95, 0.30, 0.20, 1), _TBS, "play catch in the park", ("flying disc",)),
    _a("tennis_racket", (0.27, 0.03, 0.68), "box", (0.20, 0.55, 0.30, 1), (_F,), "play tennis", ("tennis racquet",)),
    _a("skateboard", (0.80, 0.20, 0.10), "box", (0.25, 0.20, 0.18, 1), (_F,), "ride to work", ("skate board",)),
    _a("dumbbell", (0.30, 0.10, 0.10), "box", (0.25, 0.25, 0.27, 1), (_F,), "lift weights", ("hand weight",)),
    _a("jump_rope", (0.15, 0.15, 0.05), "box", (0.20, 0.70, 0.40, 1), (_S, _F), "skip for exercise", ("skipping rope",)),
    _a("yoga_mat", (0.15, 0.15, 0.61), "cylinder", (0.55, 0.35, 0.70, 1), (_F,), "do yoga", ("exercise mat",)),
    _a("bicycle_pump", (0.06, 0.06, 0.60), "cylinder", (0.15, 0.15, 0.15, 1), (_F,), "inflate a bike tyre", ("tyre pump", "air pump")),
    _a("umbrella", (0.08, 0.08, 0.90), "cylinder", (0.10, 0.12, 0.35, 1), (_F,), "stay dry in the rain", ("brolly",)),
    _a("sunglasses", (0.14, 0.05, 0.04), "box", (0.05, 0.05, 0.05, 1), _TBS, "shield my eyes from the sun", ("shades",)),
    _a("backpack", (0.30, 0.18, 0.45), "box", (0.15, 0.30, 0.25, 1), (_T, _F), "carry my belongings", ("rucksack", "school bag")),
    _a("suitcase", (0.45, 0.25, 0.65), "box", (0.20, 0.20, 0.30, 1), (_F,), "pack for a trip", ("luggage",)),
    _a("padlock", (0.05, 0.02, 0.08), "box", (0.80, 0.65, 0.20, 1), _TBS, "lock up my bike", ("lock",)),
    # --- personal care and health ----------------------------------------------------
    _a("tissue_box", (0.24, 0.12, 0.09), "box", (0.55, 0.75, 0.90, 1), _TBS, "blow my nose", ("tissues", "kleenex")),
    _a("hand_sanitizer", (0.06, 0.06, 0.18), "cylinder", (0.70, 0.88, 0.95, 0.8), _TBS, "disinfect my hands", ("hand sanitiser", "hand gel")),
    _a("mirror", (0.15, 0.02, 0.25), "box", (0.80, 0.85, 0.90, 1), _TBS, "check my reflection", ("hand mirror",)),
    _a("comb", (0.18, 0.04, 0.01), "box", (0.10, 0.10, 0.10, 1), _TBS, "tidy my hair", ("hair comb",)),
    _a("sewing_kit", (0.15, 0.10, 0.05), "box", (0.85, 0.45, 0.55, 1), _TBS, "sew on a button", ("needle and thread",)),
    _a("wallet", (0.11, 0.09, 0.02), "box", (0.30, 0.18, 0.10, 1), _TBS, "keep my cash and cards together", ("purse", "billfold")),
    _a("thermometer", (0.02, 0.01, 0.13), "box", (0.95, 0.95, 0.95, 1), _TBS, "take my temperature", ("fever thermometer",)),
    _a("first_aid_kit", (0.25, 0.10, 0.18), "box", (0.85, 0.10, 0.10, 1), (_B, _S, _F), "treat a small cut", ("medical kit", "first aid box")),
    _a("cushion", (0.40, 0.40, 0.12), "box", (0.70, 0.55, 0.35, 1), (_S, _F), "rest my head", ("pillow",)),
    _a("blanket", (0.40, 0.30, 0.10), "box", (0.65, 0.20, 0.25, 1), (_S, _F), "keep warm", ("throw",)),
    # --- cleaning, safety and repairs ------------------------------------------------
    _a("broom", (0.30, 0.08, 1.30), "box", (0.75, 0.60, 0.30, 1), (_F,), "sweep the floor", ("sweeping brush",)),
    _a("dustpan", (0.30, 0.30, 0.10), "box", (0.20, 0.35, 0.70, 1), (_F,), "collect swept-up dust", ("dust pan",)),
    _a("bucket", (0.30, 0.30, 0.30), "cylinder", (0.20, 0.45, 0.80, 1), (_F,), "carry water", ("pail",)),
    _a("vacuum_cleaner", (0.30, 0.30, 1.10), "box", (0.70, 0.15, 0.20, 1), (_F,), "vacuum the carpet", ("hoover", "vacuum")),
    _a("feather_duster", (0.10, 0.10, 0.65), "cylinder", (0.30, 0.25, 0.25, 1), (_F,), "dust the shelves", ("duster",)),
    _a("spray_bottle", (0.10, 0.06, 0.25), "box", (0.35, 0.70, 0.95, 0.8), (_B, _S, _F), "clean the windows", ("glass cleaner",)),
    _a("sponge", (0.10, 0.07, 0.03), "box", (0.95, 0.85, 0.20, 1), _TBS, "wash the dishes", ("scrubber",)),
    _a("rubber_gloves", (0.12, 0.03, 0.30), "box", (0.95, 0.85, 0.15, 1), (_B, _S), "protect my hands while cleaning", ("washing-up gloves", "cleaning gloves")),
    _a("watering_can", (0.35, 0.15, 0.25), "box", (0.25, 0.55, 0.35, 1), (_S, _F), "water the plants", ("watering pot",)),
    _a("wet_floor_sign", (0.30, 0.25, 0.60), "box", (1.00, 0.85, 0.10, 1), (_F,), "warn people about a slippery floor", ("caution sign",)),
    _a("fire_extinguisher", (0.16, 0.16, 0.50), "cylinder", (0.80, 0.05, 0.05, 1), (_F,), "put out a fire", ("extinguisher",)),
    _a("step_stool", (0.40, 0.30, 0.25), "box", (0.55, 0.40, 0.25, 1), (_F,), "reach a high shelf", ("step ladder", "footstool")),
    _a("coat_rack", (0.50, 0.50, 1.75), "cylinder", (0.40, 0.25, 0.15, 1), (_F,), "hang up my coat", ("coat stand",)),
    _a("toolbox", (0.45, 0.20, 0.20), "box", (0.80, 0.15, 0.10, 1), (_S, _F), "fix something that is broken", ("tool kit",)),
    _a("screwdriver", (0.20, 0.03, 0.03), "box", (0.95, 0.75, 0.10, 1), _TBS, "tighten a loose screw", ()),
    _a("hammer", (0.30, 0.12, 0.03), "box", (0.40, 0.25, 0.15, 1), _TBS, "drive in a nail", ()),
    _a("tape_measure", (0.07, 0.04, 0.07), "box", (0.95, 0.80, 0.10, 1), _TBS, "measure a room", ("measuring tape",)),
)

ADDABLE: dict[str, Addable] = {}
"""Every addable category by name, in catalogue order."""

for _entry in _ENTRIES:
    if _entry.category in ADDABLE:  # pragma: no cover - guards edits to the table above
        raise ValueError(f"duplicate addable category {_entry.category!r}")
    if _entry.category in RESERVED_NAMES:  # pragma: no cover
        raise ValueError(f"addable category {_entry.category!r} clashes with a base cafe name")
    ADDABLE[_entry.category] = _entry
del _entry


def _normalise(category: str) -> str:
    return "_".join(category.strip().lower().replace("-", " ").split())


def get_addable(category: str) -> Addable:
    """The `Addable` named `category` (case, spaces and hyphens are forgiven).

    Raises:
        BadInput: the category is unknown; the message names it and suggests close
            matches (by name or synonym).
    """
    if not isinstance(category, str):
        raise BadInput(f"addable category must be a string, got {category!r}")
    key = _normalise(category)
    if key in ADDABLE:
        return ADDABLE[key]
    words = key.replace("_", " ")
    by_synonym = {syn: a.category for a in ADDABLE.values() for syn in a.synonyms}
    hints: dict[str, str] = {}  # category -> hint text, first reason wins
    if words in by_synonym:
        hints[by_synonym[words]] = f"{by_synonym[words]} (synonym {words!r})"
    for name in difflib.get_close_matches(key, list(ADDABLE), n=3, cutoff=0.6):
        hints.setdefault(name, name)
    for syn in difflib.get_close_matches(words, list(by_synonym), n=3, cutoff=0.75):
        hints.setdefault(by_synonym[syn], f"{by_synonym[syn]} (synonym {syn!r})")
    if key in RESERVED_NAMES:
        msg = f"{category!r} is a base cafe object, not an addable category"
    else:
        msg = f"unknown addable category {category!r}"
    if hints:
        msg += "; did you mean: " + ", ".join(list(hints.values())[:4]) + "?"
    else:
        msg += f"; there are {len(ADDABLE)} categories, e.g. {', '.join(list(ADDABLE)[:5])}"
    raise BadInput(msg)


def categories_for_surface(surface: str) -> list[str]:
    """Names of the categories that may be placed on `surface`, in catalogue order.

    Raises:
        BadInput: `surface` is not one of `SURFACES`.
    """
    if surface not in SURFACES:
        raise BadInput(f"unknown surface {surface!r}; allowed: {', '.join(SURFACES)}")
    return [name for name, a in ADDABLE.items() if surface in a.surfaces]


def category_for_affordance(affordance: str) -> str:
    """The one category whose affordance is `affordance` (case and surrounding space forgiven).

    Raises:
        BadInput: no category has that affordance; the message suggests close ones.
    """
    key = " ".join(str(affordance).strip().lower().split())
    for a in ADDABLE.values():
        if a.affordance == key:
            return a.category
    close = difflib.get_close_matches(key, [a.affordance for a in ADDABLE.values()], n=3, cutoff=0.5)
    hint = f"; did you mean: {', '.join(repr(c) for c in close)}?" if close else ""
    raise BadInput(f"no addable category affords {affordance!r}{hint}")
