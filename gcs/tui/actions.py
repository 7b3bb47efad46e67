"""Every operator action of the TUI, once: its key, the action it runs, its footer label,
its command-palette title, its line of help, the tabs it belongs to and whether it flies
the aircraft. The app's bindings, its palette, its help screen and its footer are all made
from ``ACTIONS``, so a key cannot be bound without being documented, nor listed in the
help without being bound.

Keys that cannot fly the aircraft by accident (``VantageApp.check_action``): a key works
only on the tabs it belongs to (the footer shows each tab's keys), no single-key action
works while a text field has focus (Escape leaves the field), and an action that
``flies`` (moves the aircraft or starts something) asks first.
"""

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


class Tab(enum.StrEnum):
    """The TUI's tabs, by their pane ids."""

    MAP = "map"
    PLAN = "plan"
    VEHICLE = "vehicle"
    MISSION = "mission"
    PARAMETERS = "parameters"
    LANDING = "landing"
    LOG = "log"


EVERY_TAB = frozenset(Tab)
# where the aircraft is in view: the keys that command it work there and nowhere else
FLYING_TABS = frozenset({Tab.MAP, Tab.VEHICLE, Tab.LANDING})


@dataclass(frozen=True)
class Action:
    key: str  # Textual's key name ("question_mark", "plus", "A")
    action: str  # the app action it runs, with its arguments: "tab('map')"
    label: str  # in the footer
    help: str  # the help screen's line
    palette: str | None = None  # the command palette's title (None: not listed there)
    show: bool = False  # shown in the footer (on the tabs it belongs to)
    tabs: frozenset[Tab] = EVERY_TAB  # where the key works
    flies: bool = False  # moves the aircraft or starts something: asked first, in the help

    @property
    def binding(self) -> Binding:
        return Binding(self.key, self.action, self.label, show=self.show)

    @property
    def key_label(self) -> str:
        return {"question_mark": "?", "plus": "+", "minus": "-"}.get(self.key, self.key)


# the keys that move the aircraft belong to the Vehicle tab, where its state is in full;
# perch-and-stare's run and abort to every tab that shows the aircraft
V, M = frozenset({Tab.VEHICLE}), frozenset({Tab.MAP})
P = frozenset({Tab.MAP, Tab.PLAN})
MISSION_TABS = frozenset({Tab.MISSION})
ACTIONS: tuple[Action, ...] = (
    Action("m", "tab('map')", "Map", "the map tab"),
    Action("p", "tab('plan')", "Plan", "the plan tab"),
    Action("v", "tab('vehicle')", "Vehicle", "the vehicle tab"),
    Action("i", "tab('mission')", "Mission", "the mission tab"),
    Action("l", "tab('landing')", "Landing", "the landing tab"),
    Action("g", "tab('log')", "Log", "the log tab"),
    Action("w", "tab('parameters')", "Params", "the parameters tab (enter edits a row)"),
    Action(
        "U",
        "mission('upload')",
        "Upload",
        "upload the planned mission (asks first)",
        "Upload the planned mission",
        True,
        MISSION_TABS,
        flies=True,
    ),
    Action(
        "D",
        "mission('download')",
        "Download",
        "download the mission, vs the plan",
        "Download the vehicle's mission",
        True,
        MISSION_TABS,
    ),
    Action(
        "K",
        "mission('clear')",
        "Clear",
        "clear the mission (asks first)",
        "Clear the vehicle's mission",
        True,
        MISSION_TABS,
        flies=True,
    ),
    Action(
        "F",
        "fetch_params",
        "Fetch",
        "fetch the vehicle's parameters",
        "Fetch the vehicle's parameters",
        True,
    ),
    Action(
        "t", "map('target')", "Target", "the target at the cursor", "Set the target at the cursor", True, M
    ),
    Action("z", "map('hazard')", "Hazard", "hazard at the cursor", None, True, M),
    Action(
        "f",
        "follow",
        "Follow",
        "centre on the vehicle and follow it (again: stop)",
        "Centre on the vehicle",
        True,
        M,
    ),
    Action(
        "P", "plan('perch')", "Perches", "plan perches for the target", "Plan perches for the target", True, P
    ),
    Action(
        "C", "plan('coverage')", "Coverage", "plan coverage of the view", "Plan coverage of the view", True, P
    ),
    Action(
        "e",
        "plan('export')",
        "Export",
        "export the last plan as mission files",
        "Export the coverage missions",
        True,
        P,
    ),
    Action(
        "u",
        "plan('upload')",
        "To sim planes",
        "upload coverage to simulated planes (asks first)",
        "Upload coverage to two simulated planes",
        True,
        P,
        flies=True,
    ),
    Action(
        "r",
        "procedure('run')",
        "Perch & stare",
        "run perch-and-stare on the vehicle (asks first)",
        "Run perch-and-stare",
        True,
        FLYING_TABS,
        flies=True,
    ),
    Action(
        "x",
        "procedure('abort')",
        "Abort",
        "abort perch-and-stare (the vehicle holds)",
        "Abort perch-and-stare (hold)",
        True,
    ),
    Action("A", "vehicle('arm')", "Arm", "arm (asks first)", "Arm", True, V, flies=True),
    Action(
        "T",
        "vehicle('takeoff')",
        "Take off",
        "take off to 10 m (asks first)",
        "Take off",
        True,
        V,
        flies=True,
    ),
    Action("H", "vehicle('hold')", "Hold", "hold (asks first)", "Hold", True, V, flies=True),
    Action(
        "R", "vehicle('rtl')", "RTL", "return to launch (asks first)", "Return to launch", True, V, flies=True
    ),
    Action("L", "vehicle('land')", "Land", "land where it is (asks first)", "Land", True, V, flies=True),
    Action(
        "M",
        "vehicle('mode')",
        "Mode",
        "pick a flight mode (asks first)",
        "Flight mode...",
        True,
        V,
        flies=True,
    ),
    Action(
        "c",
        "vehicle('connect')",
        "Connect",
        "connect to a vehicle by URL",
        "Connect to a vehicle...",
        True,
        frozenset({Tab.MAP, Tab.VEHICLE}),
    ),
    Action(
        "S",
        "vehicle('simulator')",
        "Simulator",
        "start a simulated copter (asks first)",
        "Start a simulated copter",
        True,
        frozenset({Tab.VEHICLE}),
        flies=True,
    ),
    Action("question_mark", "help", "Help", "this help", show=True),
    Action("q", "quit", "Quit", "quit (asks first while a vehicle is connected)", show=True),
    *(
        Action(key, f"layer('{name}')", label, f"layer: {label}", None, False, M)
        for name, key, label in LAYERS
    ),
)
BY_ACTION = {a.action: a for a in ACTIONS}
ESCAPE_HELP = "esc leaves a text field (no single key works while one has focus)"

# keys the map canvas itself binds (it owns panning and zooming)
CANVAS_KEYS = "arrows + -  pan and zoom the map (mouse wheel zooms, a click moves the cursor)"


# the keys of the question windows, which bind their own (``gcs.tui.modals``)
MODAL_KEYS = (
    "in the approval window: a approves the descent, x or esc aborts (the vehicle holds)",
    "in a question: y yes, n or esc no",
)


def where(a: Action) -> str:
    """The tabs a key works on, for the help ('' for every tab)."""
    return "" if a.tabs == EVERY_TAB else "  [dim](" + ", ".join(sorted(a.tabs)) + ")[/]"


def help_text() -> str:
    """Every action's key, its help and the tabs it works on, one per line (the screen
    scrolls: a line is never cut), then the map's own keys and the question windows'."""
    lines = [f"{a.key_label:<3} {a.help}{where(a)}" for a in ACTIONS]
    return "\n".join(
        ["[b]Vantage keys[/]", *lines, CANVAS_KEYS, *MODAL_KEYS, ESCAPE_HELP, "ctrl+p  the command palette"]
    )


def action_of(name: str, parameters: tuple) -> Action | None:
    """The ``Action`` behind a binding Textual is checking (None: not one of ours)."""
    text = f"{name}({', '.join(repr(p) for p in parameters)})" if parameters else name
    return BY_ACTION.get(text)
