"""The device states as the robot last saw them: lights, curtains, the AC panel's display.

Fed by every observation that goes into MEM (`MultimodalMemory.update`); the readers of
`meia.perception.device_state` work on pixels, depth and the head's segmentation labels
only. A state never seen stays ``None`` (unknown to the robot).
"""

from __future__ import annotations

from collections.abc import Mapping


class DeviceMemory:
    """Last perceived ``lights`` ("on"/"off"), ``curtains`` ("open"/"closed") and ``ac`` (an `ACReading`)."""

    def __init__(self):
        self.lights: str | None = None
        self.curtains: str | None = None
        self.ac = None
        self.tick = 0  # counts the observations this memory has taken in (frame numbers are per world)
        self.seen_at: dict[str, int] = {}
        self.ac_history: list[tuple[int, object]] = []  # (tick, reading), the last 50

    def update(self, obs, labeler=None) -> None:
        from meia.perception import device_state as ds  # noqa: PLC0415

        self.tick += 1
        lights = ds.read_lights(obs)
        if lights is not None:
            self.lights, self.seen_at["lights"] = lights, self.tick
        if labeler is None or obs.segmentation is None:
            return
        if isinstance(labeler, Mapping):  # an id -> (name, category) table, as the language memory accepts
            labeler = labeler.get
        # the view's labels once for both readers; each reader runs only when its device is in view
        counts = ds.pixel_counts(obs.segmentation)
        labels = ds.labels_in_view(obs, labeler, counts)
        names = {n for n, _ in labels.values()}
        if any(n.startswith(("curtain_", "window")) for n in names):
            curtains = ds.read_curtains(obs, labeler, labels)
            if curtains is not None:
                self.curtains, self.seen_at["curtains"] = curtains, self.tick
        display = sum(counts[i] for i, (n, _) in labels.items() if n == "ac_display")
        ac = ds.read_ac_panel(obs, labeler, labels=labels) if display >= ds.MIN_DISPLAY_PX else None
        if ac is not None:
            self.ac, self.seen_at["ac"] = ac, self.tick
            self.ac_history = (self.ac_history + [(self.tick, ac)])[-50:]

    def fresh(self, what: str, since_tick: int | None) -> bool:
        """Was `what` ("lights", "curtains", "ac") seen at or after observation `since_tick` (ever, when None)?"""
        if what not in self.seen_at:
            return False
        return since_tick is None or self.seen_at[what] >= since_tick

    def seen_last(self, what: str) -> bool:
        """Was `what` read in the latest observation?"""
        return self.seen_at.get(what) == self.tick

    def first_ac_since(self, since_tick: int):
        """The first AC reading taken at or after observation `since_tick` (before anything was pressed), or None."""
        for tick, reading in self.ac_history:
            if tick >= since_tick:
                return reading
        return None

    def clear(self) -> None:
        self.__init__()

    def to_dict(self) -> dict:
        ac = None if self.ac is None else {"power": self.ac.power, "temperature": self.ac.temperature}
        return {"lights": self.lights, "curtains": self.curtains, "ac": ac, "seen_at": dict(self.seen_at)}


__all__ = ["DeviceMemory"]
