"""What the perched camera must watch: a point (POI) or a rectangular face (FOI)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planning.errors import InputError


@dataclass(frozen=True)
class Poi:
    """A point of interest in local metres."""

    position_m: tuple[float, float, float]

    @property
    def points_m(self) -> np.ndarray:
        return np.asarray([self.position_m], float)

    @property
    def centre_m(self) -> np.ndarray:
        return np.asarray(self.position_m, float)

    kind = "poi"


@dataclass(frozen=True)
class Foi:
    """A planar quadrilateral face of interest, corners counter-clockwise seen from its front.

    The outward normal follows the right-hand rule over the corners (thesis sec. 3.5);
    a face whose normal points up is an h-FOI, a vertical one a v-FOI.
    """

    corners_m: tuple[tuple[float, float, float], ...]

    def __post_init__(self) -> None:
        c = np.asarray(self.corners_m, float)
        if c.shape != (4, 3) or not np.all(np.isfinite(c)):
            raise InputError("a face of interest needs exactly 4 corners of 3 finite coordinates")
        n = _newell_normal(c)
        area2 = float(np.linalg.norm(n))
        if area2 < 1e-6:
            raise InputError("the face of interest has no area (corners collinear or repeated)")
        unit = n / area2
        off_plane = np.abs((c - c.mean(axis=0)) @ unit).max()
        if off_plane > 0.01 * max(1.0, np.sqrt(area2)):
            raise InputError(f"the face of interest is not planar (a corner is {off_plane:.2f} m off)")
        for i in range(4):
            e1, e2 = c[(i + 1) % 4] - c[i], c[(i + 2) % 4] - c[(i + 1) % 4]
            if np.dot(np.cross(e1, e2), unit) <= 0:
                raise InputError("the face of interest must be convex with corners in one turning order")

    @property
    def points_m(self) -> np.ndarray:
        return np.asarray(self.corners_m, float)

    @property
    def centre_m(self) -> np.ndarray:
        return self.points_m.mean(axis=0)

    @property
    def normal(self) -> np.ndarray:
        n = _newell_normal(self.points_m)
        return n / np.linalg.norm(n)

    @property
    def kind(self) -> str:
        return "h-foi" if abs(self.normal[2]) >= np.cos(np.radians(45)) else "v-foi"


Target = Poi | Foi


def _newell_normal(c: np.ndarray) -> np.ndarray:
    nxt = np.roll(c, -1, axis=0)
    return np.array(
        [
            np.sum((c[:, 1] - nxt[:, 1]) * (c[:, 2] + nxt[:, 2])),
            np.sum((c[:, 2] - nxt[:, 2]) * (c[:, 0] + nxt[:, 0])),
            np.sum((c[:, 0] - nxt[:, 0]) * (c[:, 1] + nxt[:, 1])),
        ]
    )
