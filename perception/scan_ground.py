"""The ground under a scan, from its lowest returns: what the altitude band is measured
from when the cloud's heights are in a datum the check does not know (NAP, ellipsoidal,
a vehicle frame whose zero is the take-off point).

The ground is the low tail of the per-cell minima: over cells of ``cell_m`` the lowest
return of each is taken, and the ``PERCENTILE``-th of those is the ground. A street, a
yard or a garden in a few cells in twenty is enough; a noise return below the ground in
one cell is not. ``share`` says how many cells lie within ``NEAR_M`` of it. A scan that
saw no ground at all (roofs wall to wall) has its lowest roof taken for the ground:
nothing in a cloud alone tells a wide flat roof from a square, so the report gives the
ground it used, and a caller that knows the frame (the procedure) sets
``altitude_reference = "frame"``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

CELL_M = 2.0
PERCENTILE = 5.0
NEAR_M = 1.0
MAX_POINTS = 200_000  # a strided sample: the minima of 2 m cells need no more


@dataclass(frozen=True)
class ScanGround:
    z_m: float  # the ground's height in the cloud's frame
    cells: int  # cells of CELL_M with a return
    share: float  # of those, the share whose lowest return is within NEAR_M of z_m

    def as_dict(self) -> dict:
        return {"z_m": round(self.z_m, 3), "cells": self.cells, "share": round(self.share, 3)}


def scan_ground(xyz: np.ndarray, cell_m: float = CELL_M) -> ScanGround:
    xyz = np.asarray(xyz, float)
    if not len(xyz):
        return ScanGround(float("nan"), 0, 0.0)
    sample = xyz[:: max(1, len(xyz) // MAX_POINTS)]
    cells = np.floor(sample[:, :2] / cell_m).astype(np.int64)
    cells -= cells.min(axis=0)
    key = cells[:, 0] * (int(cells[:, 1].max()) + 1) + cells[:, 1]
    order = np.lexsort((sample[:, 2], key))  # by cell, then height: each cell's lowest first
    first = np.ones(len(order), bool)
    first[1:] = key[order][1:] != key[order][:-1]
    minima = sample[order[first], 2]
    z = float(np.percentile(minima, PERCENTILE))
    return ScanGround(z, len(minima), float(np.mean(np.abs(minima - z) <= NEAR_M)))
