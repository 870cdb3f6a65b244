"""The device states as the robot last saw them: lights, curtains, the AC panel's display.

Fed by every observation that goes into MEM (`MultimodalMemory.update`); the readers of
`meia.perception.device_state` work on pixels, depth and the head's segmentation labels
only. A state never seen stays ``None`` (unknown to the robot).
"""

from __future__ import annotations


class DeviceMemory:
    """Last perceived ``lights`` ("on"/"off"), ``curtains`` ("open"/"closed") and ``ac`` (an `ACReading`)."""

    def __init__(self):
        self.lights: str | None = None
        self.curtains: str | None = None
        self.ac = None
        self.seen_at: dict[str, int] = {}
        self.ac_history: list[tuple[int, object]] = []  # (frame, reading), the last 50

    def update(self, obs, labeler=None) -> None:
        from meia.perception import device_state as ds  # noqa: PLC0415

        lights = ds.read_lights(obs)
        if lights is not None:
            self.lights, self.seen_at["lights"] = lights, obs.frame
        if labeler is None or obs.segmentation is None:
            return
        curtains = ds.read_curtains(obs, labeler)
        if curtains is not None:
            self.curtains, self.seen_at["curtains"] = curtains, obs.frame
        ac = ds.read_ac_panel(obs, labeler)
        if ac is not None:
            self.ac, self.seen_at["ac"] = ac, obs.frame
            self.ac_history = (self.ac_history + [(obs.frame, ac)])[-50:]

    def fresh(self, what: str, since_frame: int | None) -> bool:
        """Was `what` ("lights", "curtains", "ac") seen at or after `since_frame` (any time when None)?"""
        if what not in self.seen_at:
            return False
        return since_frame is None or self.seen_at[what] >= since_frame

    def first_ac_since(self, since_frame: int):
        """The first AC reading taken at or after `since_frame` (before anything was pressed), or None."""
        for frame, reading in self.ac_history:
            if frame >= since_frame:
                return reading
        return None

    def clear(self) -> None:
        self.__init__()

    def to_dict(self) -> dict:
        ac = None if self.ac is None else {"power": self.ac.power, "temperature": self.ac.temperature}
        return {"lights": self.lights, "curtains": self.curtains, "ac": ac, "seen_at": dict(self.seen_at)}


__all__ = ["DeviceMemory"]
