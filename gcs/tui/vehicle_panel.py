"""One vehicle's panel: mode, armed, position, altitude, attitude, GPS and EKF (and the
position source in use), speeds, the distance to its target and
distance from home (``flight_picture``), battery, link quality and mission progress,
refreshed from the GCS's ``Telemetry`` twice a second."""

from __future__ import annotations

import math

from textual.widgets import Static

from gcs.tui.flight_picture import flight_lines
from gcs.tui.flight_picture import number as _f


def describe(state) -> str:
    n, e, d = state.local_ned_m
    link = state.link
    armed = "[b red]ARMED[/]" if state.armed else "[green]disarmed[/]"
    autopilot = state.autopilot or "-"
    return "\n".join(
        [
            f"[b]vehicle {state.system_id}[/] {autopilot} {state.mav_type.replace('MAV_TYPE_', '').lower()}",
            f"mode {state.mode_label}  {armed}  {state.landed_state.lower().replace('_', ' ')}",
            f"local N {_f(n)} E {_f(e)} D {_f(d)} m",
            f"alt {_f(state.alt_rel_m)} m rel, heading {_f(state.heading_deg, '.0f')} deg",
            f"lat/lon {_f(state.lat_deg, '.6f')}, {_f(state.lon_deg, '.6f')}",
            *flight_lines(state),
            f"battery {_f(state.battery_pct, '.0f', ' %')} {_f(state.battery_v, '.1f', ' V')}",
            f"link hb {_f(link.heartbeat_age_s, '.1f', ' s')} loss {link.loss_fraction:.0%} "
            f"rtt {_f(link.rtt_s * 1000 if math.isfinite(link.rtt_s) else math.nan, '.0f', ' ms')}",
            f"mission item {state.mission_current if state.mission_current >= 0 else '-'},"
            f" {len(state.mission_reached)} reached",
        ]
    )


class VehiclePanel(Static):
    def __init__(self, vehicle, **kwargs) -> None:
        super().__init__("", **kwargs)
        self.vehicle = vehicle

    def on_mount(self) -> None:
        self.refresh_state()
        self.set_interval(0.5, self.refresh_state)

    def refresh_state(self) -> None:
        self.update(describe(self.vehicle.state))
