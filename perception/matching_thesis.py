"""The thesis's moment-based rotation-invariant template matching (sec. 4.5), the baseline.

1. Trim the contour image by the minimum enclosing circle of its pixels (centre C,
   radius r; the erratum's full extent C - r .. C + r) and find its principal orientation
   from second-order central moments, theta = 1/2 atan2(2 mu11, mu20 - mu02) (eq. 4-5 as
   corrected).
2. At every window position of the map, trim the map by the same circle and find its
   principal orientation. This is vectorized: the six circle-masked raw moments of every
   window are correlations of the map with the kernels disk * u^a v^b (``cv2.filter2D``).
3. Align the orientations, try the four ambiguous rotations (+0, 90, 180, 270 degrees),
   and take the normalized cross-correlation (eq. 4-6) of the aligned template with the
   trimmed window. Window orientations are binned to ``bin_deg`` so that the template is
   rotated once per bin, not once per window; the correlation is OpenCV's masked
   TM_CCOEFF_NORMED over the circle.
4. The peak of the correlation matrix is the match; r_pa and r_fspd (eq. 4-7) come from
   the matrix, with the second peak the highest local maximum away from the peak.

Status: the baseline, selectable with ``--matcher thesis`` (``LandingCheckParams.matcher``).
``benchmarks/landing_accuracy.py`` runs it beside the fast matcher. On a template cut
from the map itself it recovers the pose at every heading tried (0, 30, 100, 200 and 290
degrees; within its 1-degree bins, 14-16 s each over a 60 m window), so the method is
implemented as described; on real scans it is let down by what the method cannot see:
an unoriented contour image cannot tell a wall's roof side, so a near-symmetric contour
set fits its 180-degree twin about as well as the truth, and a near-isotropic one makes
the principal orientation ill-conditioned (mu20 ~ mu02), so the true window can fall in
the wrong orientation bin. Measured on the same map: a 15 m template (eigenvalue
anisotropy 0.56) is found; a 12 m one around the same point (anisotropy 0.10) is matched
to its 180-degree twin, and accepted.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from perception.match_result import MatchResult, rejected, translation_for
from planning.city.raster import RasterFrame
from planning.param_bounds import Bounded, within


@dataclass(frozen=True)
class ThesisMatchParams(Bounded):
    bin_deg: float = within(1.0, 0.1, 45)
    r_pa_min: float = within(0.70, 0, 1)
    r_fspd_min: float = within(0.20, 0, 1)
    second_peak_exclusion_px: int = within(20, 0, 10000)


def _orientation(mu20, mu02, mu11):
    return 0.5 * np.arctan2(2 * mu11, mu20 - mu02)


def _trim(contour: np.ndarray):
    ys, xs = np.nonzero(contour)
    (cx, cy), r = cv2.minEnclosingCircle(np.column_stack([xs, ys]).astype(np.float32))
    r = int(np.ceil(r))
    side = 2 * r + 1
    out = np.zeros((side, side), np.float32)
    x0, y0 = round(cx) - r, round(cy) - r
    src = contour[max(y0, 0) : y0 + side, max(x0, 0) : x0 + side].astype(np.float32)
    out[max(-y0, 0) : max(-y0, 0) + src.shape[0], max(-x0, 0) : max(-x0, 0) + src.shape[1]] = src
    disk = np.zeros((side, side), np.uint8)
    cv2.circle(disk, (r, r), r, 1, -1)
    return out * disk, disk, (float(x0 + r), float(y0 + r)), r


def match_thesis(
    contour: np.ndarray,
    contour_frame: RasterFrame,
    map_img: np.ndarray,
    map_frame: RasterFrame,
    params: ThesisMatchParams = ThesisMatchParams(),
) -> MatchResult:
    tmpl, disk, (tcx, tcy), r = _trim(contour)
    m = cv2.moments(tmpl)
    theta_t = _orientation(m["mu20"], m["mu02"], m["mu11"])
    ref = map_img.astype(np.float32)
    if ref.shape[0] <= 2 * r + 1 or ref.shape[1] <= 2 * r + 1:
        return rejected("the search window is smaller than the scan")
    # circle-masked moments of every window (centred at each pixel)
    v, u = np.mgrid[-r : r + 1, -r : r + 1].astype(np.float32)
    d = disk.astype(np.float32)

    def corr(kernel):
        return cv2.filter2D(ref, cv2.CV_32F, kernel, borderType=cv2.BORDER_CONSTANT)

    m00 = corr(d)
    m10, m01 = corr(d * u), corr(d * v)
    m20, m02, m11 = corr(d * u * u), corr(d * v * v), corr(d * u * v)
    with np.errstate(divide="ignore", invalid="ignore"):
        xb, yb = m10 / m00, m01 / m00
        mu20, mu02, mu11 = m20 / m00 - xb * xb, m02 / m00 - yb * yb, m11 / m00 - xb * yb
    theta_w = np.nan_to_num(_orientation(mu20, mu02, mu11))
    # valid window centres: the whole circle inside the map image
    side = 2 * r + 1
    rows, cols = ref.shape[0] - side + 1, ref.shape[1] - side + 1
    theta_valid = theta_w[r : r + rows, r : r + cols]
    bins = np.round(np.degrees(theta_valid) / params.bin_deg).astype(int)
    gamma = np.full((rows, cols), -1.0, np.float32)
    rot_of = np.zeros((rows, cols), np.float32)
    for b in np.unique(bins):
        where = bins == b
        for k in range(4):
            # image rotation by the angle that takes the template's axis onto the window's
            angle = np.degrees(b * np.radians(params.bin_deg) - theta_t) + 90 * k
            mrot = cv2.getRotationMatrix2D((r, r), -angle, 1.0)
            t_rot = cv2.warpAffine(tmpl, mrot, (side, side), flags=cv2.INTER_LINEAR) * d
            if float(t_rot.max()) <= 0:
                continue
            ncc = cv2.matchTemplate(ref, t_rot, cv2.TM_CCOEFF_NORMED, mask=disk.astype(np.float32))
            ncc = np.nan_to_num(ncc, nan=-1.0, posinf=-1.0, neginf=-1.0)
            better = where & (ncc > gamma)
            gamma[better] = ncc[better]
            rot_of[better] = angle
    pi, pj = np.unravel_index(int(np.argmax(gamma)), gamma.shape)
    peak = float(gamma[pi, pj])
    # the image angle maps to a metric yaw of the opposite sense (image y points south)
    yaw = float((-rot_of[pi, pj]) % 360)
    centre_map = map_frame.to_metric(np.array([[pj + r, pi + r]], float))[0]
    centre_cloud = contour_frame.to_metric(np.array([[tcx, tcy]]))[0]
    x_m, y_m = translation_for(centre_map, centre_cloud, yaw)
    mean = float(gamma[gamma > -1].mean()) if (gamma > -1).any() else 0.0
    dil = cv2.dilate(gamma, np.ones((5, 5), np.uint8))
    local_max = (gamma == dil) & (gamma > -1)
    yy, xx = np.nonzero(local_max)
    far = np.hypot(yy - pi, xx - pj) > params.second_peak_exclusion_px
    second = float(gamma[yy[far], xx[far]].max()) if far.any() else 0.0
    p_ = max(peak, 1e-9)
    r_pa, r_fspd = (p_ - mean) / p_, (p_ - max(second, 0.0)) / p_
    accepted = r_pa >= params.r_pa_min and r_fspd >= params.r_fspd_min and peak > 0
    reason = "accepted" if accepted else f"r_pa {r_pa:.0%}, r_fspd {r_fspd:.0%} (need 70 % and 20 %)"
    return MatchResult(
        float(x_m),
        float(y_m),
        yaw,
        float(r_pa),
        float(r_fspd),
        bool(accepted),
        peak,
        float(np.clip(r_fspd, 0, 1) * peak),
        reason=reason,
    )
