"""The procedure's record of itself: each transition with its state, reason and time since
the start, the time spent in each state, and a listener told of each one (the TUI, the
terminal). The state in force is what an interrupted run reports it was doing."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from missions.procedures.clock import Clock
from missions.procedures.state import State


@dataclass(frozen=True)
class Transition:
    t_s: float
    state: State
    reason: str

    def as_dict(self) -> dict:
        return {"t_s": round(self.t_s, 2), "state": self.state, "reason": self.reason}


class Journal:
    def __init__(
        self,
        log: list[Transition],
        state_s: dict[str, float],
        clock: Clock,
        on_transition: Callable[[Transition], None] | None = None,
    ) -> None:
        self.log, self.state_s, self.clock, self.on_transition = log, state_s, clock, on_transition
        self.t0 = clock.monotonic()
        self.state: State | None = None
        self._since = self.t0

    def go(self, state: State, reason: str) -> None:
        now = self.clock.monotonic()
        if self.state is not None:
            self.state_s[self.state] = self.state_s.get(self.state, 0.0) + now - self._since
        self.state, self._since = state, now
        t = Transition(now - self.t0, state, reason)
        self.log.append(t)
        if self.on_transition is not None:
            self.on_transition(t)
