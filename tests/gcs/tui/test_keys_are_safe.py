"""Keys that cannot fly the aircraft by accident. With each text field of each tab focused
in turn, no action of the key table is enabled. Every printable character is typed, as key
presses, into the parameter search (a text field takes every key), and Escape leaves it.
No vehicle command, procedure, simulator, upload or clear is sent. A key that moves the
aircraft or starts something is enabled only on the tabs it belongs to, and there it asks
first; on the Parameters tab it does nothing. The footer shows each tab's keys.

(Textual's pilot waits for the screen to settle after every key, about 0.2 s in this app,
so 95 characters into each of the Plan tab's thirty fields would take ten minutes. The
enabled check covers every field and every tab; the real presses cover one field, and
each flying key on a tab of its own and on one where it does not belong.)"""

from __future__ import annotations

import asyncio
import string

import pytest
from textual.widgets import Input

from gcs.tui.actions import ACTIONS, Tab
from gcs.tui.app import VantageApp
from gcs.tui.landing_pane import LandingPane
from gcs.tui.mission_pane import MissionPane
from gcs.tui.plan_pane import PlanPane
from gcs.tui.vehicle_tab import VehicleTab
from tests.gcs.tui.test_tui import SIZE, SPEC, simulated_copter

# what a key could send or start: each records instead of acting
SPIED = [
    (VehicleTab, "_command"),
    (VehicleTab, "start_sim"),
    (VehicleTab, "connect"),
    (LandingPane, "run"),
    (MissionPane, "transfer"),
    (PlanPane, "upload_coverage"),
]
TYPED = "".join(ch for ch in string.printable if ch not in "\t\n\r\x0b\x0c")


def key_of(ch: str) -> str:
    names = {" ": "space", "?": "question_mark", "+": "plus", "-": "minus"}
    return names.get(ch, ch) if ch.isalnum() or ch in names else ch


async def show(pilot, app, tab: Tab, focus=None) -> None:
    """``tab`` active, ``focus`` (or nothing) focused, settled."""
    for _ in range(100):
        app.action_tab(tab.value)
        await pilot.pause()
        app.set_focus(focus)
        await pilot.pause()
        if app.active_tab == tab:
            return
    raise AssertionError(f"the {tab} tab never showed")


def _enabled(app) -> list[str]:
    """The key table's actions Textual would run now."""
    return [a.key for a in ACTIONS if app.check_action(*_parsed(a.action))]


def _parsed(action: str) -> tuple[str, tuple]:
    name, _, rest = action.partition("(")
    return name, tuple(p.strip().strip("'") for p in rest.rstrip(")").split(",") if p.strip())


@pytest.mark.timeout(600)  # the pilot's 0.2 s a key, on a slow day
def test_no_printable_key_sends_a_command_from_any_field_or_tab(singapore, tmp_path, monkeypatch):
    sent: list[str] = []
    for cls, name in SPIED:
        monkeypatch.setattr(cls, name, lambda *a, _n=f"{cls.__name__}.{name}", **k: sent.append(_n))

    async def go():
        with simulated_copter(singapore, speedup=1.0) as session:
            app = VantageApp(singapore, SPEC, session, out_dir=tmp_path)
            async with app.run_test(size=SIZE) as pilot:
                await pilot.pause(0.2)
                fields = typed_into = 0
                kinds_typed: set[str] = set()
                for tab in Tab:
                    await show(pilot, app, tab)
                    for field in app.query_one(f"#{tab.value}").query(Input):
                        field.focus()
                        await pilot.pause()
                        assert app.focused is field
                        assert _enabled(app) == [], f"keys live in {field.id} on {tab}"
                        fields += 1
                        if field.type != "text" or field.type in kinds_typed:
                            continue
                        kinds_typed.add(field.type)
                        await pilot.press(*(key_of(ch) for ch in TYPED))
                        assert app.screen is app.screen_stack[0], f"a question opened from a field on {tab}"
                        assert app.focused is field and app.active_tab == tab  # typed, nothing else
                        await pilot.press("escape")  # escape leaves the field
                        assert app.focused is None
                        typed_into += 1
                assert fields >= 10 and typed_into >= 1  # the plan form's fields and the parameter search
                assert sent == []
                # the original fault: typing RTL_ALT on the Parameters tab with no field focused
                await show(pilot, app, Tab.PARAMETERS)
                for ch in "RTL_ALT":
                    await pilot.press(key_of(ch))
                assert app.screen is app.screen_stack[0] and sent == []

    asyncio.run(go())


@pytest.mark.timeout(600)
def test_a_key_that_flies_asks_first_and_works_only_on_its_tabs(singapore, tmp_path, monkeypatch):
    sent: list[str] = []
    for cls, name in SPIED:
        monkeypatch.setattr(cls, name, lambda *a, _n=f"{cls.__name__}.{name}", **k: sent.append(_n))
    flying = [a for a in ACTIONS if a.flies]
    assert {a.key for a in flying} >= {"A", "T", "H", "R", "L", "M", "S", "r", "U", "K", "u"}

    async def go():
        with simulated_copter(singapore, speedup=1.0) as session:
            app = VantageApp(singapore, SPEC, session, out_dir=tmp_path)
            async with app.run_test(size=SIZE) as pilot:
                await pilot.pause(0.2)
                app.query_one(MissionPane).planned = type("Planned", (), {"items": (1, 2)})()  # to upload
                for tab in Tab:  # the whole matrix, by the check Textual makes before a key runs
                    await show(pilot, app, tab)
                    enabled = set(_enabled(app))
                    for action in flying:
                        assert (action.key in enabled) == (tab in action.tabs), f"{action.key} on {tab}"
                # and each key pressed: on a tab where it belongs (it asks), then on Parameters
                homes = {a.key: next(t for t in Tab if t in a.tabs) for a in flying}
                for home in sorted(set(homes.values())):
                    await show(pilot, app, home)
                    for action in (a for a in flying if homes[a.key] == home):
                        await pilot.press(action.key)
                        assert app.screen is not app.screen_stack[0], f"{action.key} on {home} did not ask"
                        while app.screen is not app.screen_stack[0]:
                            await pilot.press("escape")  # declined: nothing is sent
                        app.set_focus(None)
                await show(pilot, app, Tab.PARAMETERS)
                for action in flying:
                    await pilot.press(action.key)
                    assert app.screen is app.screen_stack[0], f"{action.key} worked on the Parameters tab"
                assert sent == []

    asyncio.run(go())


def test_the_footer_shows_each_tabs_own_keys(singapore, tmp_path):
    async def go():
        with simulated_copter(singapore, speedup=1.0) as session:
            app = VantageApp(singapore, SPEC, session, out_dir=tmp_path)
            async with app.run_test(size=(200, 48)) as pilot:
                await pilot.pause(0.2)
                shown = {}
                for tab in (Tab.VEHICLE, Tab.PARAMETERS):
                    await show(pilot, app, tab)
                    await pilot.pause(0.1)
                    keys = {b.binding.key for b in app.screen.active_bindings.values() if b.enabled}
                    shown[tab] = keys
                assert {"A", "T", "R", "L", "M", "S", "x"} <= shown[Tab.VEHICLE]
                assert not {"A", "T", "R", "L", "S"} & shown[Tab.PARAMETERS]
                assert "F" in shown[Tab.PARAMETERS] and "x" in shown[Tab.PARAMETERS]

    asyncio.run(go())
