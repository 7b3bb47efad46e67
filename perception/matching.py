"""Localizing the scan in the offline map: contour image -> (x, y, yaw) (thesis sec. 4.5).

``match_fast`` is Vantage's matcher: a rotation sweep of OpenCV's normalized
cross-correlation (``cv2.matchTemplate``, FFT-based) between the blurred roof-contour
image of the scan and the blurred contour map, coarse to fine. The coarse pass runs at
``coarse_factor`` times the resolution over every ``coarse_step_deg``; the best few
hypotheses are refined at full resolution within ±``coarse_step_deg``. Blurring turns a
one-pixel contour into a ridge, so the score degrades gracefully with noise, scale
error and partial scans instead of collapsing.

Acceptance follows eq. 4-7: r_pa (peak against the mean of the score surface) and
r_fspd (peak against the best *distinct* hypothesis: more than ``distinct_m`` away or
``distinct_deg`` turned) must both reach the thesis's thresholds (70 % and 20 %).
The transform maps a cloud point p to the map as R(yaw) p + (x_m, y_m).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from planning.city.raster import RasterFrame
from planning.geo import rotate_deg


@dataclass(frozen=True)
class MatchParams:
    blur_sigma_px: float = 2.0
    coarse_factor: int = 4
    coarse_step_deg: float = 3.0
    fine_step_deg: float = 0.5
    refine_top: int = 3
    distinct_m: float = 2.0
    distinct_deg: float = 10.0
    r_pa_min: float = 0.70
    r_fspd_min: float = 0.20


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

    def as_dict(self) -> dict:
        return {k: (round(v, 4) if isinstance(v, float) else v) for k, v in vars(self).items()}

    def to_map(self, xy_cloud: np.ndarray) -> np.ndarray:
        """(N, 2) cloud points -> map: R(yaw) p + (x_m, y_m)."""
        return rotate_deg(np.atleast_2d(xy_cloud)[:, :2], self.yaw_deg) + np.array([self.x_m, self.y_m])


def translation_for(centre_map: np.ndarray, centre_cloud: np.ndarray, yaw_deg: float) -> tuple[float, float]:
    """The (x_m, y_m) that, with ``yaw_deg``, carries ``centre_cloud`` onto ``centre_map``."""
    t = np.asarray(centre_map, float) - rotate_deg(np.asarray(centre_cloud, float)[None, :2], yaw_deg)[0]
    return float(t[0]), float(t[1])


def _blurred(img: np.ndarray, sigma: float) -> np.ndarray:
    f = img.astype(np.float32)
    return cv2.GaussianBlur(f, (0, 0), sigma) if sigma > 0 else f


def _rotated(template: np.ndarray, yaw_deg: float) -> np.ndarray:
    """The template turned by ``yaw_deg`` (counter-clockwise in metric x-y) on a canvas that holds it."""
    h, w = template.shape
    side = int(np.ceil(np.hypot(h, w))) | 1
    m = cv2.getRotationMatrix2D((w / 2 - 0.5, h / 2 - 0.5), yaw_deg, 1.0)  # image y points south
    m[:, 2] += [(side - w) / 2, (side - h) / 2]
    return cv2.warpAffine(template, m, (side, side), flags=cv2.INTER_LINEAR, borderValue=0)


def _scores(map_img, tmpl):
    if tmpl.shape[0] > map_img.shape[0] or tmpl.shape[1] > map_img.shape[1]:
        return None
    if float(tmpl.max()) <= 0:
        return None
    return cv2.matchTemplate(map_img, tmpl, cv2.TM_CCOEFF_NORMED)


def match_fast(
    contour: np.ndarray,
    contour_frame: RasterFrame,
    map_img: np.ndarray,
    map_frame: RasterFrame,
    params: MatchParams = MatchParams(),
) -> MatchResult:
    """Best (x, y, yaw) placing the scan's contour image in the map's (same resolution)."""
    res = map_frame.resolution_m
    k = params.coarse_factor
    t_full = _blurred(contour, params.blur_sigma_px)
    m_full = _blurred(map_img, params.blur_sigma_px)
    t_small = cv2.resize(t_full, None, fx=1 / k, fy=1 / k, interpolation=cv2.INTER_AREA)
    m_small = cv2.resize(m_full, None, fx=1 / k, fy=1 / k, interpolation=cv2.INTER_AREA)
    hyps = []  # (score, yaw, centre col, centre row) at coarse scale
    surfaces = {}
    for yaw in np.arange(0.0, 360.0, params.coarse_step_deg):
        tmpl = _rotated(t_small, yaw)
        s = _scores(m_small, tmpl)
        if s is None:
            continue
        half = tmpl.shape[0] / 2 - 0.5
        surfaces[yaw] = (s, half)
        _, mx, _, loc = cv2.minMaxLoc(s)
        hyps.append((mx, yaw, loc[0] + half, loc[1] + half))
    if not hyps:
        return MatchResult(0.0, 0.0, 0.0, 0.0, 0.0, False, 0.0, 0.0)
    hyps.sort(reverse=True)
    best = None
    margin = 2 * k  # full-resolution pixels searched around each coarse hypothesis
    for _, yaw0, ccol, crow in hyps[: params.refine_top]:
        # the coarse centre pixel (c) covers full-resolution pixels k*c .. k*c + k - 1
        fcol, frow = ccol * k + (k - 1) / 2, crow * k + (k - 1) / 2
        for yaw in np.arange(
            yaw0 - params.coarse_step_deg, yaw0 + params.coarse_step_deg + 1e-9, params.fine_step_deg
        ):
            tmpl = _rotated(t_full, yaw)
            half = tmpl.shape[0] / 2 - 0.5
            c0 = max(int(np.rint(fcol - half)) - margin, 0)
            r0 = max(int(np.rint(frow - half)) - margin, 0)
            sub = m_full[r0 : r0 + tmpl.shape[0] + 2 * margin, c0 : c0 + tmpl.shape[1] + 2 * margin]
            s = _scores(sub, tmpl)
            if s is None:
                continue
            _, mx, _, loc = cv2.minMaxLoc(s)
            if best is None or mx > best[0]:
                best = (mx, float(yaw), c0 + loc[0] + half, r0 + loc[1] + half)
    if best is None:
        return MatchResult(0.0, 0.0, 0.0, 0.0, 0.0, False, 0.0, 0.0)
    peak, yaw, mcol, mrow = best
    centre_map = map_frame.to_metric(np.array([[mcol, mrow]]))[0]
    h, w = contour.shape
    centre_cloud = contour_frame.to_metric(np.array([[w / 2 - 0.5, h / 2 - 0.5]]))[0]
    x_m, y_m = translation_for(centre_map, centre_cloud, yaw)
    # eq. 4-7, both terms on the coarse surfaces (scores of one scale are comparable):
    # the winner's coarse score against the mean of its surface and against the best
    # hypothesis that is a different place or a different heading
    win_ccol, win_crow = (mcol - (k - 1) / 2) / k, (mrow - (k - 1) / 2) / k
    peak_c, second, mean = -1.0, -1.0, 0.0
    for yaw_c, (surf, half) in surfaces.items():
        dyaw = abs((yaw_c - yaw + 180) % 360 - 180)
        rows, cols = np.indices(surf.shape)
        dist_m = np.hypot(cols + half - win_ccol, rows + half - win_crow) * res * k
        same = (dist_m <= params.distinct_m) & (dyaw <= params.distinct_deg)
        if same.any():
            val = float(surf[same].max())
            if val > peak_c:
                peak_c, mean = val, float(surf.mean())
        if (~same).any():
            second = max(second, float(surf[~same].max()))
    peak_c = max(peak_c, 1e-9)
    r_pa = (peak_c - mean) / peak_c
    r_fspd = (peak_c - max(second, 0.0)) / peak_c
    accepted = r_pa >= params.r_pa_min and r_fspd >= params.r_fspd_min and peak > 0
    confidence = float(np.clip(min(r_fspd / params.r_fspd_min, 2.0) / 2.0 * peak, 0.0, 1.0))
    return MatchResult(
        float(x_m),
        float(y_m),
        float(yaw % 360),
        float(r_pa),
        float(r_fspd),
        bool(accepted),
        float(peak),
        confidence,
    )
