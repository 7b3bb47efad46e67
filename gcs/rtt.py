"""Retransmission timeout from measured round trips (Jacobson/Karels, as TCP's RFC 6298).

Lock-step MAVLink protocols (missions, FTP, commands) wait one timeout per lost packet;
a fixed 1.5 s timeout on a 40 ms link makes every loss cost 37 round trips. The
estimate starts at the spec's value and follows the link; samples come only from
exchanges sent once (Karn's rule), so a retransmission never shrinks the timeout.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class RttEstimator:
    initial_s: float
    ceiling_s: float
    floor_s: float = 0.02
    srtt_s: float | None = None
    rttvar_s: float = 0.0
    backoff: float = 1.0
    samples: int = 0

    def sample(self, rtt_s: float) -> None:
        if rtt_s <= 0:
            return
        if self.srtt_s is None:
            self.srtt_s, self.rttvar_s = rtt_s, rtt_s / 2
        else:
            self.rttvar_s = 0.75 * self.rttvar_s + 0.25 * abs(self.srtt_s - rtt_s)
            self.srtt_s = 0.875 * self.srtt_s + 0.125 * rtt_s
        self.backoff = 1.0
        self.samples += 1

    @property
    def timeout_s(self) -> float:
        # 4 deviations plus a small allowance for the peer's own processing time
        base = self.initial_s if self.srtt_s is None else self.srtt_s + max(4 * self.rttvar_s, 0.01) + 0.005
        return min(max(base * self.backoff, self.floor_s), self.ceiling_s)

    def timeout_for(self, initial_s: float, ceiling_s: float) -> float:
        """The timeout for an exchange whose spec value is ``initial_s``: that value until the
        link has been measured, then the estimate, never above ``ceiling_s``."""
        if self.srtt_s is None:
            return min(initial_s * self.backoff, ceiling_s)
        return min(self.timeout_s, ceiling_s)

    def on_timeout(self) -> None:
        # mild: a telemetry radio loses packets to noise, not to congestion we cause
        self.backoff = min(self.backoff * 1.25, 2.0 if self.srtt_s is not None else 6.0)
