"""Faults in the world and in the models: seeded, named, off by default (issue 13, ``--faults``).

A fault spec is a string: ``none`` (the default), ``default`` (every kind at its default rate, below),
or ``kind=p`` pairs that may follow ``default`` (``default,slip=0.3``, ``miss=0.5,drop=0.2``). Each kind
fires independently with probability `p` at the moment it can happen, from one seeded random stream
per world, so the same seed and spec give the same faults.

World faults (`WorldFaults`, attached with `install`; the robot's boundary `RobotIO` consults it):

``slip``
    a grasp that closed on an item lets it go: the hand ends empty and the item falls where it was
    (the grasp reports it, as a hand's grip sensor would);
``drop``
    a held item (a cup, bread, milk) falls from the hand half-way along a drive: it lies on the floor
    and the hand is empty when the robot gets there;
``stock``
    a station is out of stock for a while: operating it makes nothing, this time and the next
    ``STOCK_OUT_PRESSES - 1`` times (the machine clicks; no cup appears); the press after an outage
    always makes its item;
``block``
    a passer-by steps into the planned path ~1 m ahead of the robot: the bumper stops the base, the
    robot re-plans around; the guest walks away ``BLOCK_SECONDS`` of driving later;
``miss``
    a button press does not register: the palm reaches the button but nothing gives way;
``taken``
    (the pipeline) while the robot leads a group to the table it chose, another guest sits down at
    it: the robot sees it when it gets there and leads the group on to another table.

Model faults (`meia.models.faults.FaultyModel`, wrapped around any `ChatModel`):

``model_timeout``, ``model_rate_limit``
    the call raises `ModelTimeout` / `ModelRateLimited` (what a backend raises after its own retries);
``model_malformed``
    the reply is cut in the middle of its JSON;
``model_unknown``
    the reply names a table and an object that do not exist in place of the first ones it named.

How the robot copes is the business of the layers above (the skills look at what they did, the agent
repairs, retries and re-plans within its bounds); `log` records every fault that fired, so a result can
name the fault behind each failure.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field

from meia.errors import BadInput

WORLD_KINDS = ("slip", "drop", "stock", "block", "miss", "taken")
MODEL_KINDS = ("model_timeout", "model_rate_limit", "model_malformed", "model_unknown")
KINDS = WORLD_KINDS + MODEL_KINDS
DEFAULT_RATES = {"slip": 0.1, "drop": 0.05, "stock": 0.15, "block": 0.1, "miss": 0.1, "taken": 0.1,
                 "model_timeout": 0.05, "model_rate_limit": 0.05, "model_malformed": 0.05, "model_unknown": 0.05}
STOCK_OUT_PRESSES = 2
"""A station out of stock makes nothing this many times in a row."""
BLOCK_SECONDS = 0.0
"""How long a passer-by stays in the way after the bumper stopped the robot: gone by the next drive."""


def parse_faults(spec: str | None) -> dict[str, float]:
    """``{kind: p}`` of a fault spec (see the module docstring); bad specs -> `BadInput`."""
    if spec is None:
        return {}
    if not isinstance(spec, str):
        raise BadInput(f"bad --faults {spec!r}: give none, default or kind=p pairs")
    text = spec.strip()
    if text in ("", "none", "off"):
        return {}
    rates: dict[str, float] = {}
    for k, part in enumerate(p.strip() for p in text.split(",")):
        if part == "default" and k == 0:
            rates.update(DEFAULT_RATES)
            continue
        name, sep, value = part.partition("=")
        name = name.strip()
        if not sep or name not in KINDS:
            raise BadInput(f"bad --faults part {part!r}: use default, or kind=p with kind one of {', '.join(KINDS)}")
        try:
            p = float(value)
        except ValueError:
            raise BadInput(f"bad --faults {name}={value!r}: p must be a number from 0 to 1") from None
        if not 0.0 <= p <= 1.0:
            raise BadInput(f"bad --faults {name}={value!r}: p must be a number from 0 to 1")
        rates[name] = p
    return {k: v for k, v in rates.items() if v > 0}


def fault_spec(rates: dict[str, float]) -> str:
    """The canonical spec string of `rates` (``none`` when empty)."""
    return ",".join(f"{k}={rates[k]:g}" for k in KINDS if rates.get(k)) or "none"


@dataclass
class WorldFaults:
    """The world's fault stream: `fires(kind)` draws, `log` keeps what fired (kind, detail, frame)."""

    rates: dict[str, float]
    seed: int = 0
    log: list[dict] = field(default_factory=list)
    out_of_stock: dict[str, int] = field(default_factory=dict)

    def __post_init__(self):
        self._rng = random.Random(f"meia-faults-{self.seed}")

    def fires(self, kind: str) -> bool:
        p = self.rates.get(kind, 0.0)
        return p > 0 and self._rng.random() < p

    def note(self, kind: str, detail: str, frame: int | None = None) -> None:
        self.log.append({"kind": kind, "detail": detail, "frame": frame})

    def stock_empty(self, station: str, frame: int | None = None) -> bool:
        """Is `station` out of stock for this press? (starts an outage when ``stock`` fires)."""
        left = self.out_of_stock.get(station, 0)
        if left < 0:  # just restocked: this press makes its item
            self.out_of_stock[station] = 0
            return False
        if left == 0 and self.fires("stock"):
            left = STOCK_OUT_PRESSES
            self.note("stock", f"{station} out of stock for {STOCK_OUT_PRESSES} presses", frame)
        if left:
            self.out_of_stock[station] = left - 1 if left > 1 else -1
            return True
        return False


def install(world, spec: str | None, seed: int = 0) -> WorldFaults | None:
    """Attach the world faults of `spec` to `world` (None when the spec has none)."""
    rates = {k: v for k, v in parse_faults(spec).items() if k in WORLD_KINDS}
    world.faults = WorldFaults(rates, seed) if rates else None
    return world.faults


def model_rates(spec: str | None) -> dict[str, float]:
    """The model-fault part of `spec`."""
    return {k: v for k, v in parse_faults(spec).items() if k in MODEL_KINDS}


def passer_by(world, path, at_m: float) -> str | None:
    """A standing guest put on the polyline `path` [(x, y), ...] `at_m` metres along it (the ``block``
    fault); None when that spot is not free floor. Returns the body's name (remove it when it walks on)."""
    import math

    from meia.sim import guests as G

    walked = 0.0
    for (ax, ay), (bx, by) in zip(path, path[1:]):
        d = math.hypot(bx - ax, by - ay)
        if d > 0 and walked + d >= at_m:
            t = (at_m - walked) / d
            x, y, yaw = ax + (bx - ax) * t, ay + (by - ay) * t, math.atan2(by - ay, bx - ax) + math.pi / 2
            break
        walked += d
    else:
        return None
    if not G._FreeSpace(world).free(x, y):
        return None
    n = G._next_number(world)
    name = f"guest_{n}"
    G._rebuild(world, name, "standing", (x, y), yaw, number=n, group=None, profile="passer_by", chair=None,
               seated_at=None)
    return name
