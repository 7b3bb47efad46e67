"""Modal questions: a yes/no confirmation, and the descent approval - the only way the UI
commands a descent."""

from __future__ import annotations

from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.widgets import Button, Label, Static


class ConfirmScreen(ModalScreen[bool]):
    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("y", "answer(True)", "Yes"),
        Binding("n,escape", "answer(False)", "No"),
    ]

    def __init__(self, question: str) -> None:
        super().__init__()
        self.question = question

    def compose(self) -> ComposeResult:
        with Vertical(id="dialog"):
            yield Label(self.question, id="question")
            with Horizontal(id="buttons"):
                yield Button("Yes (y)", id="yes", variant="warning")
                yield Button("No (n)", id="no", variant="primary")

    def action_answer(self, yes: bool) -> None:
        self.dismiss(yes)

    def on_button_pressed(self, event: Button.Pressed) -> None:
        self.dismiss(event.button.id == "yes")


def verdict_lines(request, match_params, landing_params) -> list[str]:
    """The numbers the operator approves on, each beside its threshold."""
    m, z = request.report.match, request.report.zones[0]
    mp, lp = match_params, landing_params

    def row(label: str, value: str, op: str, limit: str, ok: bool) -> str:
        return f"{label:<13} {value:>9} {op} {limit:<8} {'[green]ok[/]' if ok else '[red]NO[/]'}"

    verdict = "[b green]LAND[/]" if request.report.land else "[b red]DO NOT LAND[/]"
    moved = f"  (asked again: the zone moved {request.moved_m:.2f} m)" if request.again else ""
    lines = [
        f"Perch {request.perch_rank} on roof {request.perch.building_id}{moved}",
        "",
        row("match r_pa", f"{m.r_pa:.0%}", ">=", f"{mp.r_pa_min:.0%}", m.r_pa >= mp.r_pa_min),
        row("match r_fspd", f"{m.r_fspd:.0%}", ">=", f"{mp.r_fspd_min:.0%}", m.r_fspd >= mp.r_fspd_min),
        row("pose pinned", f"{m.support_m:.1f} m", ">=", f"{mp.support_min_m:.1f} m",
            m.support_m >= mp.support_min_m),
        f"pose          x {m.x_m:.2f} m, y {m.y_m:.2f} m, yaw {m.yaw_deg:.2f} deg, scale {m.scale:.3f}",
        row("inclination", f"{z.inclination_deg:.1f} deg", "<", f"{lp.inclination_max_deg:.0f} deg",
            z.inclination_deg < lp.inclination_max_deg),
        row("roughness", f"{z.roughness_mm:.0f} mm", "<", f"{lp.roughness_max_mm:.0f} mm",
            z.roughness_mm < lp.roughness_max_mm),
        f"zone points   {z.points}, {z.obstacle_points} standing above it",
        "",
        f"verdict: {verdict} - {request.report.reason}",
    ]  # fmt: skip
    return lines


class ApprovalScreen(ModalScreen[bool]):
    """Approve (a) or abort (x / escape) the descent onto the localized zone."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("a", "answer(True)", "Approve descent"),
        Binding("x,escape", "answer(False)", "Abort"),
    ]

    def __init__(self, request, match_params, landing_params) -> None:
        super().__init__()
        self.request = request
        self.lines = verdict_lines(request, match_params, landing_params)

    def compose(self) -> ComposeResult:
        with Vertical(id="dialog"):
            yield Label("[b]Descend onto the landing zone?[/]", id="question")
            yield Static("\n".join(self.lines), id="approval-verdict")
            with Horizontal(id="buttons"):
                yield Button("Approve (a)", id="approve", variant="success")
                yield Button("Abort (x)", id="abort", variant="error")

    def action_answer(self, yes: bool) -> None:
        self.dismiss(yes)

    def on_button_pressed(self, event: Button.Pressed) -> None:
        self.dismiss(event.button.id == "approve")


class HelpScreen(ModalScreen[None]):
    """Every key, scrolling where the terminal is short; escape, ? or q closes it."""

    BINDINGS: ClassVar[list[BindingType]] = [Binding("escape,question_mark,q", "close", "Close")]

    def __init__(self, text: str) -> None:
        super().__init__()
        self.text = text

    def compose(self) -> ComposeResult:
        from textual.containers import VerticalScroll

        with VerticalScroll(id="help-dialog"):
            yield Static(self.text, id="help-text")

    def action_close(self) -> None:
        self.dismiss(None)


class ModeScreen(ModalScreen[str | None]):
    """Pick a flight mode by name from the vehicle's own autopilot's list (enter picks)."""

    BINDINGS: ClassVar[list[BindingType]] = [Binding("escape", "pick(None)", "Cancel")]

    def __init__(self, names: list[str], release: str = "") -> None:
        """``release``: whose list it is ("ardupilotmega 4.0.7")."""
        super().__init__()
        self.names, self.release = names, release

    def compose(self) -> ComposeResult:
        from textual.widgets import OptionList

        with Vertical(id="dialog"):
            of = f" of {self.release}" if self.release else ""
            yield Label(f"Flight mode{of} (enter picks, escape cancels)", id="question")
            yield OptionList(*self.names, id="modes")

    def on_option_list_option_selected(self, event) -> None:
        self.dismiss(self.names[event.option_index])

    def action_pick(self, name: str | None) -> None:
        self.dismiss(name)


class ConnectScreen(ModalScreen[str | None]):
    """A connection string (udp:127.0.0.1:14550, tcp:HOST:PORT, /dev/ttyUSB0,57600)."""

    BINDINGS: ClassVar[list[BindingType]] = [Binding("escape", "cancel", "Cancel")]

    def compose(self) -> ComposeResult:
        from textual.widgets import Input

        with Vertical(id="dialog"):
            yield Label("Connect to a vehicle (enter connects, escape cancels)", id="question")
            yield Input("udp:127.0.0.1:14550", id="url")

    def on_input_submitted(self, event) -> None:
        self.dismiss(event.value.strip() or None)

    def action_cancel(self) -> None:
        self.dismiss(None)


class ValueScreen(ModalScreen[float | None]):
    """A new value for a parameter: a finite number, or escape for none."""

    BINDINGS: ClassVar[list[BindingType]] = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, name: str, current: str) -> None:
        super().__init__()
        self.param_name, self.current = name, current

    def compose(self) -> ComposeResult:
        from textual.widgets import Input

        with Vertical(id="dialog"):
            yield Label(f"{self.param_name} (now {self.current}): enter sets, escape cancels", id="question")
            yield Input(self.current, id="value", type="number")

    def on_input_submitted(self, event) -> None:
        import math

        try:
            value = float(event.value)
        except ValueError:
            return
        if math.isfinite(value):
            self.dismiss(value)

    def action_cancel(self) -> None:
        self.dismiss(None)
