"""Whether a plan in one process can hold its skies: refused in a line before minutes of
ray casting end in the kernel's out-of-memory killer.

One process keeps every point's sky (``Horizon``, 14.4 KB a point at 3 deg) through
stages I and II. The whole Singapore CBD at 2 m would hold 31.7 GB; tiles on Ray cast and
free them in bands (``sky_bands``) and are the way to plan it.
"""

from __future__ import annotations

import os

from planning.coverage.horizon import Horizon
from planning.errors import InputError

# the skies may take this share of the machine's memory; the rest is the mesh, the
# surface, the view search's arrays and the operator's other programs
SKY_SHARE = 0.5


def physical_memory_bytes() -> int:
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def check_sky_memory(points: int, step_deg: float, memory_bytes: int | None = None) -> None:
    need = points * Horizon.sky_bytes(step_deg)
    have = physical_memory_bytes() if memory_bytes is None else memory_bytes
    if need > SKY_SHARE * have:
        raise InputError(
            f"{points:,} surface points need {need / 1e9:.3g} GB of skies at {step_deg:g} deg in one process,"
            f" more than half of this machine's {have / 2**30:.3g} GiB: plan in tiles (--workers N), which"
            " casts and frees them in bands, or coarsen --interval-m or horizon_step_deg"
        )
