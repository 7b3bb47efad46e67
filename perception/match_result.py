"""What a matcher answers: the transform cloud -> map and how far to trust it.

A cloud point p maps to the map as scale * R(yaw) p + (x_m, y_m). ``scale`` is 1 unless
the matcher estimates it (a visual-odometry frame can be off in scale by a few percent).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from planning.geo import rotate_deg


@dataclass(frozen=True)
class MatchResult:
    x_m: float
    y_m: float
    yaw_deg: float
    r_pa: float
    r_fspd: float
    accepted: bool
    peak: float
    confidence: float
    scale: float = 1.0
    inlier_fraction: float = float("nan")  # share of the scan's outline lying on the map's
    constraint: float = float("nan")  # weakest eigenvalue of the normalized fit (decides if scale is fitted)
    support_m: float = float("nan")  # metres of matched outline holding the weakest direction
    contradiction: float = float("nan")  # share of map edges seen in the scan without a height step
    scale_observed: bool = False  # False: the outline could not fix scale, 1 was assumed
    sigma_xy_m: float = float("nan")  # predicted 1-sigma of the position at the scan's reference point
    sigma_yaw_deg: float = float("nan")
    reason: str = ""
    evidence: dict = field(default_factory=dict)  # every acceptance test's value, by name
    posed: bool = True  # False: no pose was fitted at all (x, y, yaw mean nothing)
    # the eaves fitted in the match (perception.matching.fitted_eaves): how far the scan's
    # roof outline lies outside the map's wall lines, beyond the map's own push (the prior),
    # its 1-sigma, and whether it was taken out before the pose was judged
    eaves_m: float = float("nan")
    eaves_sigma_m: float = float("nan")
    eaves_applied: bool = False

    def as_dict(self) -> dict:
        out = {k: (round(v, 4) if isinstance(v, float) else v) for k, v in vars(self).items()}
        out["evidence"] = {k: round(float(v), 4) for k, v in self.evidence.items()}
        return out

    def to_map(self, xy_cloud: np.ndarray) -> np.ndarray:
        """(N, 2) cloud points -> map."""
        xy = np.atleast_2d(xy_cloud)[:, :2]
        return self.scale * rotate_deg(xy, self.yaw_deg) + np.array([self.x_m, self.y_m])

    def to_cloud(self, xy_map: np.ndarray) -> np.ndarray:
        """(N, 2) map points -> cloud (the inverse of eq. 4-8/4-9)."""
        xy = np.atleast_2d(np.asarray(xy_map, float))[:, :2]
        return rotate_deg(xy - np.array([self.x_m, self.y_m]), -self.yaw_deg) / self.scale

    def expressed(self, local_to_map: Callable[[np.ndarray], np.ndarray], probe_cloud_xy) -> MatchResult:
        """The same match with its transform into another map frame: the similarity that
        best carries the cloud's ``probe_cloud_xy`` (the scan's own extent) to where
        ``local_to_map`` takes their image under this match. A conformal projection
        (RD, UTM) is a similarity to micrometres over a scan, so the fit is exact there;
        its heading absorbs the frame's turn (grid against true north), its scale the
        projection's scale factor."""
        if not self.posed:
            return self
        src = np.atleast_2d(np.asarray(probe_cloud_xy, float))[:, :2]
        dst = np.asarray(local_to_map(self.to_map(src)), float)[:, :2]
        # least-squares similarity (Umeyama) in complex form: dst ~ z * src + t
        s0, d0 = src.mean(axis=0), dst.mean(axis=0)
        a, b = src - s0, dst - d0
        ac, bc = a[:, 0] + 1j * a[:, 1], b[:, 0] + 1j * b[:, 1]
        z = np.vdot(ac, bc) / max(float(np.vdot(ac, ac).real), 1e-12)
        t = complex(*d0) - z * complex(*s0)
        return replace(
            self,
            x_m=float(t.real),
            y_m=float(t.imag),
            yaw_deg=float(np.degrees(np.angle(z)) % 360),
            scale=float(abs(z)),
        )


def rejected(reason: str) -> MatchResult:
    return MatchResult(0.0, 0.0, 0.0, 0.0, 0.0, False, 0.0, 0.0, reason=reason, posed=False)


def translation_for(centre_map: np.ndarray, centre_cloud: np.ndarray, yaw_deg: float) -> tuple[float, float]:
    """The (x_m, y_m) that, with ``yaw_deg``, carries ``centre_cloud`` onto ``centre_map``."""
    t = np.asarray(centre_map, float) - rotate_deg(np.asarray(centre_cloud, float)[None, :2], yaw_deg)[0]
    return float(t[0]), float(t[1])
