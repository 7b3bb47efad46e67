"""Every operator action of the TUI, once: its key, the action it runs, its footer label,
its command-palette title and its line of help. The app's bindings, its palette and its
help screen are all made from ``ACTIONS``, so a key cannot be bound without being
documented, nor listed in the help without being bound."""

from __future__ import annotations

import enum
from dataclasses import dataclass

from textual.binding import Binding

from gcs.tui.map_layers import LAYERS


class MapVerb(enum.StrEnum):
    TARGET = "target"  # the point of interest at the cursor
    HAZARD = "hazard"  # a hazard at the cursor


class PlanVerb(enum.StrEnum):
    PERCH = "perch"
    COVERAGE = "coverage"  # of the map's view
    EXPORT = "export"  # the last plan as mission files
    UPLOAD = "upload"  # coverage to simulated planes


class VehicleVerb(enum.StrEnum):
    """The vehicle commands (``vehicle_tab.Command``) and the ways to get a vehicle."""

    ARM = "arm"
    TAKEOFF = "takeoff"
    HOLD = "hold"
    RTL = "rtl"
    LAND = "land"
    MODE = "mode"
    CONNECT = "connect"
    SIMULATOR = "simulator"


class ProcedureVerb(enum.StrEnum):
    RUN = "run"
    ABORT = "abort"


@dataclass(frozen=True)
class Action:
    key: str  # Textual's key name ("question_mark", "plus", "A")
    action: str  # the app action it runs, with its arguments: "tab('map')"
    label: str  # in the footer
    help: str  # the help screen's line
    palette: str | None = None  # the command palette's title (None: not listed there)
    show: bool = False  # shown in the footer

    @property
    def binding(self) -> Binding:
        return Binding(self.key, self.action, self.label, show=self.show)

    @property
    def key_label(self) -> str:
        return {"question_mark": "?", "plus": "+", "minus": "-"}.get(self.key, self.key)


ACTIONS: tuple[Action, ...] = (
    Action("m", "tab('map')", "Map", "the map tab", show=True),
    Action("p", "tab('plan')", "Plan", "the plan tab", show=True),
    Action("v", "tab('vehicle')", "Vehicle", "the vehicle tab", show=True),
    Action("i", "tab('mission')", "Mission", "the mission tab", show=True),
    Action("l", "tab('landing')", "Landing", "the landing tab", show=True),
    Action("g", "tab('log')", "Log", "the log tab", show=True),
    Action("w", "tab('parameters')", "Params", "the parameters tab (enter edits a row)"),
    Action("U", "mission('upload')", "Upload", "upload the planned mission", "Upload the planned mission"),
    Action(
        "D",
        "mission('download')",
        "Download",
        "download the mission, vs the plan",
        "Download the vehicle's mission",
    ),
    Action(
        "K",
        "mission('clear')",
        "Clear",
        "clear the mission (asks first)",
        "Clear the vehicle's mission",
    ),
    Action(
        "F",
        "fetch_params",
        "Fetch params",
        "fetch the vehicle's parameters",
        "Fetch the vehicle's parameters",
    ),
    Action(
        "t",
        "map('target')",
        "Target",
        "the target at the cursor",
        "Set the target at the cursor",
        True,
    ),
    Action("z", "map('hazard')", "Hazard", "hazard at the cursor"),
    Action(
        "P", "plan('perch')", "Plan perch", "plan perches for the target", "Plan perches for the target", True
    ),
    Action("C", "plan('coverage')", "Coverage", "plan coverage of the view", "Plan coverage of the view"),
    Action(
        "e",
        "plan('export')",
        "Export",
        "export the last plan as mission files",
        "Export the coverage missions",
    ),
    Action(
        "u",
        "plan('upload')",
        "Upload coverage",
        "upload coverage to simulated planes",
        "Upload coverage to two simulated planes",
    ),
    Action(
        "r",
        "procedure('run')",
        "Perch & stare",
        "run perch-and-stare on the vehicle",
        "Run perch-and-stare",
        True,
    ),
    Action(
        "x",
        "procedure('abort')",
        "Abort",
        "abort perch-and-stare (vehicle holds)",
        "Abort perch-and-stare (hold)",
        True,
    ),
    Action("A", "vehicle('arm')", "Arm", "arm (asks first)", "Arm"),
    Action("T", "vehicle('takeoff')", "Take off", "take off to 10 m (asks first)", "Take off"),
    Action("H", "vehicle('hold')", "Hold", "hold (asks first)", "Hold"),
    Action("R", "vehicle('rtl')", "RTL", "return to launch (asks first)", "Return to launch"),
    Action("L", "vehicle('land')", "Land", "land where it is (asks first)", "Land"),
    Action("M", "vehicle('mode')", "Mode", "pick a flight mode (asks first)", "Flight mode..."),
    Action(
        "c", "vehicle('connect')", "Connect", "connect to a vehicle by URL", "Connect to a vehicle...", True
    ),
    Action("S", "vehicle('simulator')", "Simulator", "start a simulated copter", "Start a simulated copter"),
    Action("question_mark", "help", "Help", "this help", show=True),
    Action("q", "quit", "Quit", "quit", show=True),
    *(Action(key, f"layer('{name}')", label, f"layer: {label}") for name, key, label in LAYERS),
)

# keys the map canvas itself binds (it owns panning and zooming)
CANVAS_KEYS = "arrows + -  pan and zoom the map (mouse wheel zooms, a click moves the cursor)"


def help_text(width: int = 42) -> str:
    """Every action's key and help, in two columns (the list is longer than a screen)."""
    lines = [f"{a.key_label:<3} {a.help}" for a in ACTIONS]
    half = (len(lines) + 1) // 2
    left, right = lines[:half], lines[half:]
    rows = [f"{a:<{width}}  {b}" for a, b in zip(left, [*right, ""], strict=False)]
    return "\n".join(["[b]Vantage keys[/]", *rows, CANVAS_KEYS, "ctrl+p  the command palette"])
