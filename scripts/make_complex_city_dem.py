"""Writes data/scenarios/complex_city_dem.npy: the seeded two-hill terrain of the complex
city scenario (thesis fig. 2.19 has uneven terrain but gives no numbers): 31 x 31 cells of
2 m, two Gaussian hills (6 m and 4 m) and a 2 m hollow, lowest point at 0 m."""

from pathlib import Path

import numpy as np

y, x = np.mgrid[0:31, 0:31] * 2.0 - 30.0
h = (
    6 * np.exp(-((x - 12) ** 2 + (y - 10) ** 2) / 250)
    + 4 * np.exp(-((x + 14) ** 2 + (y + 8) ** 2) / 180)
    - 2 * np.exp(-(x**2 + (y - 18) ** 2) / 120)
)
h -= h.min()
out = Path(__file__).resolve().parents[1] / "data" / "scenarios" / "complex_city_dem.npy"
np.save(out, np.round(h, 3))
print(f"{out}: {h.shape}, {h.min():.2f}-{h.max():.2f} m")
