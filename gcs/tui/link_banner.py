"""The banner an operator cannot miss: a lost link, or a GCS heartbeat that stopped.

It is empty (and takes no room) while all is well. Ten times a second it reads the
commanded vehicle's link: no packet for ``LOST_AFTER_S`` (its streams run at 4 Hz or more,
its heartbeat at 1 Hz) is "LINK LOST" with the age of the last one and what the vehicle's
own failsafe will do (``Vehicle.failsafe``, read once on connecting), shown within 2 s of
the cut; a GCS heartbeat that has not gone out for two periods (``gcs.heartbeat``) is
named with its fault, since the vehicle's failsafe counts it as the GCS gone.
"""

from __future__ import annotations

from textual.message import Message
from textual.widgets import Static

LOST_AFTER_S = 1.5  # no message at all: half a second past a heartbeat-only link's period
CHECK_S = 0.1  # a check is one attribute read; the banner's lag is this plus the UI loop's


def lost_text(vehicle) -> str:
    """'' while packets come, else the banner's "LINK LOST" line."""
    if vehicle is None:
        return ""
    age = vehicle.state.link.packet_age_s
    if age <= LOST_AFTER_S:
        return ""
    failsafe = vehicle.failsafe
    then = f"; the vehicle's failsafe: {failsafe.describe()}" if failsafe is not None else ""
    return f"LINK LOST {age:.1f} s ago (vehicle {vehicle.info.system_id}){then}"


def banner_text(vehicle, lost: str | None = None) -> str:
    """'' while all is well, else the lines the banner shows (``lost``: ``lost_text``,
    where the caller has it already)."""
    if vehicle is None:
        return ""
    lines = [lost_text(vehicle) if lost is None else lost]
    health = vehicle.link.heartbeat_health()
    if health is not None and health.stalled:
        lines.append(health.describe())
    return "\n".join(line for line in lines if line)


class LinkBanner(Static):
    class LinkChanged(Message):
        """The link was lost (``lost``) or is back: the app's title says it."""

        def __init__(self, lost: bool) -> None:
            super().__init__()
            self.lost = lost

    def __init__(self, vehicle_of, **kwargs) -> None:
        """``vehicle_of()``: the vehicle commands go to (None: nothing to watch)."""
        super().__init__("", **kwargs)
        self._vehicle_of = vehicle_of
        self._lost = False
        self.lost_at_age_s: float | None = None  # the last packet's age when "LINK LOST" went up

    def on_mount(self) -> None:
        self.display = False
        self.set_interval(CHECK_S, self.check)

    def check(self) -> None:
        vehicle = self._vehicle_of()
        lost_line = lost_text(vehicle)
        text = banner_text(vehicle, lost_line)
        self.display = bool(text)
        self.update(text)
        lost = bool(lost_line)
        if lost != self._lost:
            self.lost_at_age_s = vehicle.state.link.packet_age_s if lost else None
            self.post_message(self.LinkChanged(lost))
        self._lost = lost
