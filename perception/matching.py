"""Localizing the scan in the offline map (thesis sec. 4.5): Vantage's matcher.

Both outlines are oriented samples (``perception.edges``): points on roof edges with the
roof's outward normal. Knowing which side of an edge the roof is on is what the thesis's
moment-based matcher lacks; it removes the 180-degree twin and most false matches.

1. Heading candidates: the circular cross-correlation of the two outlines' normal-angle
   histograms (length-weighted, 1 degree bins) peaks at the headings that align the
   scan's walls with the map's. The best ``yaw_candidates`` peaks replace a sweep over
   all 360 degrees; the ``yaw_local_top`` of them whose position peak (2) is highest are
   tried again at ``yaw_local_deg`` around them: 18 correlations a check instead of 24
   around all 8. The accuracy benchmark (seeds 11000-11399 and the 50 airborne patches
   on both maps) gave every figure to the trial at 5 and 6; at 4 and 3, one trial's
   heading moved the second look's heading p95 from 0.59 to 0.61 degrees.
2. Position per heading: the scan's outline, rotated, is correlated with the map's over
   the search window as one complex image, e^{i phi} weighted by length
   (``cv2.matchTemplate``, FFT-based, on the real and imaginary parts). The score is the
   mean of cos(phi_scan - phi_map) over the scan's outline, blurred over ``blur_sigma_m``:
   1 when every scan edge lies on a map edge facing the same way, negative when they
   face away. Positions are confined to ``search_radius_m`` around the prior.
3. The best distinct hypotheses are refined by point-to-line ICP against the map's
   samples (paired through ``perception.nearest_sample``), solving for rotation,
   translation and, if asked, scale (regularized towards 1), with correspondences gated
   by distance and normal agreement.
4. Acceptance needs all of: eq. 4-7's r_pa >= 70 % on the winning correlation surface
   and r_fspd >= 20 % between the winner and the best *distinct* refined hypothesis
   (more than ``distinct_m`` or ``distinct_deg`` away), at least ``inlier_min`` of the
   scan's outline on the map's outline after refinement, and a fit that pins every
   direction: at least ``support_min_m`` metres of matched outline must hold the weakest
   horizontal direction once heading (and scale) are solved for, so a scan of one
   straight wall, which could slide along it, is refused. Measured in metres of wall,
   not as a unitless eigenvalue, the test does not depend on how the outline is spread
   around the reference point: an earlier normalized-eigenvalue limit refused well-pinned
   corners whose heading and scale happened to correlate with position. Then the dearer
   tests: where the outline cannot fix scale, rigid fits across the vehicle's scale
   uncertainty that fit nearly as well must agree with the fit at scale 1 (within
   ``scale_spread_max_m`` and ``scale_spread_max_deg``); the outline's two halves,
   refitted apart, must agree where both pin the pose; and no pose along the weakest
   direction may fit nearly as well (the valley test).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import NamedTuple

import cv2
import numpy as np

from perception.edges import OrientedEdges
from perception.height_grid import HeightGrid
from perception.match_result import MatchResult, rejected
from perception.nearest_sample import NearestSample
from perception.second_core import shared_map
from planning.city.raster import RasterFrame
from planning.columns import column_max, column_min, row_norm
from planning.geo import wrap_deg
from planning.param_bounds import Bounded, within


@dataclass(frozen=True)
class MatchParams(Bounded):
    coarse_resolution_m: float = within(0.4, 0.05, 5)
    # the map's outline is sampled on a raster of this cell, the scan's at the thesis's
    # r_es = 0.1 m (0.15 m took a third of the time but made two more false acceptances
    # on seeds 0-3199)
    map_sample_m: float = within(0.1, 0.01, 2)
    blur_sigma_m: float = within(0.6, 0, 10)
    yaw_candidates: int = within(8, 1, 360)
    yaw_nms_deg: float = within(8.0, 0, 180)
    yaw_local_deg: tuple[float, ...] = within((-2.0, 0.0, 2.0), -180, 180)
    yaw_local_top: int = within(5, 0, 360)  # the candidates, best peak first, tried at yaw_local_deg
    peaks_per_yaw: int = within(3, 1, 100)
    hypotheses: int = within(6, 1, 200)
    distinct_m: float = within(2.0, 0, 100)
    distinct_deg: float = within(10.0, 0, 180)
    # the last 3 on the full outline
    icp_gates_m: tuple[float, ...] = within((2.0, 1.0, 0.6, 0.35, 0.3, 0.3, 0.3), 0.01, 50)
    fine_refine_top: int = within(3, 0, 200)  # hypotheses refined again on the full outline
    icp_sparse_every: int = within(3, 1, 100)  # hypotheses are first refined on every third outline sample
    normal_agree_deg: float = within(40.0, 0, 180)
    inlier_m: float = within(0.3, 0.01, 10)
    estimate_scale: bool = True
    scale_prior_sigma: float = within(0.05, 0.001, 1)
    scale_starts: tuple[float, ...] = within((0.93, 1.07), 0.5, 2)  # besides 1, for the best hypotheses
    # the +-10 % a visual-odometry frame is specified to stay within
    scale_max_error: float = within(0.11, 0, 0.5)
    lever_m: float = within(10.0, 0.1, 1000)
    # the halves of the outline, refitted apart, must agree this well
    split_max_m: float = within(1.0, 0, 100)
    split_max_deg: float = within(2.0, 0, 180)
    split_max_scale: float = within(0.1, 0, 1)
    valley_step_m: float = within(1.5, 0.01, 50)  # refits this far either way along the weakest direction...
    valley_ratio_max: float = within(0.9, 0, 10)  # ...must fit clearly worse, or the pose slides
    # along an outline, residuals this far apart count as independent
    correlation_m: float = within(1.0, 0.01, 100)
    # how far refinement may carry the pose past the search radius
    window_slack_m: float = within(3.0, 0, 100)
    # either side of a map edge, where the scan's heights are read
    height_probe_m: float = within(0.6, 0.01, 10)
    height_step_m: float = within(1.0, 0, 100)
    contradiction_max: float = within(0.35, 0, 1)
    r_pa_min: float = within(0.70, 0, 1)
    r_fspd_min: float = within(0.20, 0, 1)
    inlier_min: float = within(0.30, 0, 1)
    score_min: float = within(0.28, 0, 1)  # the outline's share on the map's times (1 - contradiction)
    support_min_m: float = within(2.5, 0, 1e6)  # metres of matched outline holding the weakest direction
    scale_constraint_min: float = within(0.06, 0, 10)  # below it the outline cannot fix scale: fit rigidly
    # how far the vehicle frame's scale may be off (its odometry's specification): where the
    # outline cannot fix scale, rigid fits at 1 -+ this and half of it that fit at least
    # scale_sweep_ratio as well as the fit at 1 must put the pose within scale_spread_max_m
    # and scale_spread_max_deg
    scale_uncertainty: float = within(0.10, 0, 0.5)
    scale_sweep_ratio: float = within(0.9, 0, 1)
    scale_spread_max_m: float = within(0.5, 0, 100)
    scale_spread_max_deg: float = within(1.0, 0, 180)
    # the eaves: the offset of the scan's roof outline from the map's wall lines along their
    # normals, first read at each of the best poses (the median over the pairs within
    # eaves_gate_m); where it is larger than eaves_sigmas of its own uncertainty it is
    # fitted with the pose (``_eaves_taken_out``) and taken out of the outline before the
    # pose is scored and judged (about 0 for a map traced from the roofs)
    fit_eaves: bool = True
    eaves_gate_m: float = within(0.7, 0.05, 5)
    eaves_sigmas: float = within(3.0, 0, 100)
    eaves_max_m: float = within(1.0, 0, 5)


def _rot(yaw_deg: float) -> np.ndarray:
    c, s = np.cos(np.radians(yaw_deg)), np.sin(np.radians(yaw_deg))
    return np.array([[c, -s], [s, c]])


def _angle_histogram(edges: OrientedEdges, sigma_bins: float = 1.5) -> np.ndarray:
    deg = np.degrees(edges.angle_rad()) % 360
    h = np.bincount(np.floor(deg).astype(int) % 360, edges.length_m, 360)
    k = np.arange(-6, 7)
    g = np.exp(-0.5 * (k / sigma_bins) ** 2)
    return np.convolve(np.concatenate([h[-6:], h, h[:6]]), g / g.sum(), mode="valid")


def yaw_candidates(scan: OrientedEdges, ref: OrientedEdges, p: MatchParams) -> list[float]:
    """Headings that best align the scan's wall directions with the map's, best first."""
    hs, hm = _angle_histogram(scan), _angle_histogram(ref)
    corr = np.real(np.fft.ifft(np.conj(np.fft.fft(hs)) * np.fft.fft(hm)))  # corr[k]: scan turned by k
    order = np.argsort(-corr)
    out: list[float] = []
    for k in order:
        if all(abs(wrap_deg(k - c)) > p.yaw_nms_deg for c in out):
            out.append(float(k))
        if len(out) == p.yaw_candidates:
            break
    return out


def _complex_image(edges: OrientedEdges, frame: RasterFrame) -> np.ndarray:
    """(rows, cols, 2) float32: length-weighted (cos, sin) of the normals, per pixel."""
    return _complex_raster(edges.xy_m, edges.normal, edges.length_m, frame)


def _complex_raster(xy: np.ndarray, normal: np.ndarray, length: np.ndarray, frame: RasterFrame) -> np.ndarray:
    """``_complex_image`` of samples given as arrays: both channels summed by one
    ``bincount`` over interleaved bins (the same sums, in the same order, as two)."""
    rows, cols = frame.shape
    # RasterFrame.to_pixel's arithmetic, by coordinate (no (N, 2) array to stride over)
    c = np.rint((xy[:, 0] - frame.x_min_m) / frame.resolution_m - 0.5).astype(int)
    r = np.rint((frame.y_max_m - xy[:, 1]) / frame.resolution_m - 0.5).astype(int)
    ok = (c >= 0) & (c < cols) & (r >= 0) & (r < rows)
    flat = 2 * (r[ok] * cols + c[ok])
    w = length[ok]
    weights = np.concatenate([w * normal[ok, 0], w * normal[ok, 1]])
    both = np.bincount(np.concatenate([flat, flat + 1]), weights, 2 * rows * cols)
    return both.reshape(rows, cols, 2).astype(np.float32)


class _MapSpectrum:
    """``cv2.matchTemplate(m_img, t, TM_CCORR)`` for every template, the map transformed
    once. The two channels are a complex image, and Re(M conj T) summed over a template
    is the channels' correlations summed, what OpenCV's matchTemplate returns; it
    transforms the map again for every template (and scipy's FFT took 2.4 times as long
    as OpenCV's here). A circular correlation at the map's size equals the linear one at
    every offset where the template lies wholly inside the map, the only ones kept. The
    templates are shared with the check's helper thread when it is free."""

    def __init__(self, m_img: np.ndarray):
        self.rows, self.cols = m_img.shape[:2]
        self.size = (cv2.getOptimalDFTSize(self.rows), cv2.getOptimalDFTSize(self.cols))
        self.m = cv2.dft(_padded(m_img, self.size), flags=cv2.DFT_COMPLEX_OUTPUT)

    def correlations(self, templates: list[np.ndarray]) -> list[np.ndarray]:
        return shared_map(self._one, templates)

    def _one(self, t: np.ndarray) -> np.ndarray:
        spectrum = cv2.dft(_padded(t, self.size), flags=cv2.DFT_COMPLEX_OUTPUT, nonzeroRows=t.shape[0])
        corr = cv2.idft(cv2.mulSpectrums(self.m, spectrum, 0, conjB=True), flags=cv2.DFT_SCALE)
        return corr[: self.rows - t.shape[0] + 1, : self.cols - t.shape[1] + 1, 0]  # a view: callers crop it


def _padded(img: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """``img`` at the top left of zeros of ``size``."""
    bottom, right = size[0] - img.shape[0], size[1] - img.shape[1]
    return cv2.copyMakeBorder(img, 0, bottom, 0, right, cv2.BORDER_CONSTANT, value=0)


@dataclass(frozen=True)
class _Hypothesis:
    score: float
    yaw_deg: float
    centre_m: np.ndarray  # where the scan's reference point lands in the map


def _surface_peaks(surface, valid, count, t0, res, offset_px=(0, 0)):
    """Up to ``count`` local maxima (score, translation) of a correlation surface, cropped
    ``offset_px`` (columns, rows) from the full one's corner."""
    s = np.where(valid, surface, -np.inf).astype(np.float32)
    dil = cv2.dilate(s, np.ones((5, 5), np.uint8))
    rows, cols = np.nonzero((s == dil) & valid)
    order = np.argsort(-s[rows, cols])[:count]
    c0, r0 = offset_px
    return [
        (float(s[rows[i], cols[i]]), t0 + np.array([(c0 + cols[i]) * res, -(r0 + rows[i]) * res]))
        for i in order
    ]


@dataclass(frozen=True)
class Quality:
    """How well one pose fits (``_Refiner.quality``)."""

    inlier: float  # share of the outline's length within inlier_m of the map's
    constraint: float  # weakest eigenvalue of the normalized fit
    support_m: float = 0.0  # metres of matched wall holding the weakest horizontal direction
    support_xy: np.ndarray = field(default_factory=lambda: np.zeros((2, 2)))
    weak_dir: np.ndarray | None = None  # the horizontal direction the outline pins least
    sigma_xy_m: float = np.inf  # predicted 1-sigma of the reference point
    sigma_yaw_deg: float = np.inf


def map_lookup(ref: OrientedEdges, p: MatchParams) -> NearestSample:
    """The nearest-sample table of the map's outline for ICP (its samples sit one raster
    cell apart); ``match_fast`` takes it ready-made when it was built beside the scan's work."""
    return NearestSample(ref.xy_m, float(np.median(ref.length_m)), max(p.icp_gates_m) + 0.5)


class _Pairs(NamedTuple):
    """The scan's samples under K poses, (K, N) each: where they land, which have a map
    sample within the gate facing the same way, which sample, and its normal."""

    x: np.ndarray
    y: np.ndarray
    ok: np.ndarray
    j: np.ndarray
    nx: np.ndarray
    ny: np.ndarray


class _Refiner:
    """Point-to-line ICP of the scan's samples onto the map's, similarity or rigid."""

    def __init__(
        self,
        scan: OrientedEdges,
        ref: OrientedEdges,
        p0: np.ndarray,
        p: MatchParams,
        like: _Refiner | None = None,
        lookup: NearestSample | None = None,
    ):
        """``like``: a refiner on the same map whose lookup table and sparse map samples
        this one shares (they are the map's, built once a match); ``lookup``: the map's
        table (``map_lookup``), when it was built already."""
        self.scan, self.ref, self.p0, self.p = scan, ref, p0, p
        if like is None:
            self.nearest = lookup if lookup is not None else map_lookup(ref, p)
            self.ref_sparse = ref.subset(np.arange(len(ref)) % p.icp_sparse_every == 0)
            n, m = ref.normal, ref.xy_m
            self.ref_offset = n[:, 0] * m[:, 0] + n[:, 1] * m[:, 1]  # each map sample's line: n . x = this
            self.ref_nx, self.ref_ny = n[:, 0].copy(), n[:, 1].copy()
        else:
            self.nearest, self.ref_sparse, self.ref_offset = like.nearest, like.ref_sparse, like.ref_offset
            self.ref_nx, self.ref_ny = like.ref_nx, like.ref_ny
        self.cos_agree = np.cos(np.radians(p.normal_agree_deg))
        self.local = scan.xy_m - p0
        # the fitted eaves, where the heights' steps are looked for (a refiner made like
        # another judges the same outline)
        self.eaves_m = like.eaves_m if like is not None else 0.0
        self._qualities: dict[tuple[float, float, float, float], Quality] = {}

    @cached_property
    def rigid_p(self) -> MatchParams:
        """The parameters of a rigid fit (only the judged winner needs them)."""
        return replace(self.p, estimate_scale=False)

    def _pairs(self, yaw, scale, centre, gate):
        """(q, ok, j): the scan's samples placed by the pose, which have a map sample within
        ``gate`` facing the same way (``normal_agree_deg``), and which sample."""
        r = np.radians(yaw)
        a, b = np.array([scale * np.cos(r)]), np.array([scale * np.sin(r)])
        pairs = self._pairs_many(a, b, np.asarray(centre, float)[None, :2], gate)
        return np.column_stack([pairs.x[0], pairs.y[0]]), pairs.ok[0], pairs.j[0]

    def refine(self, yaw, centre, scale=1.0, gates=()):
        return self.refine_many([(yaw, centre, scale)], gates)[0]

    def _pairs_many(self, a, b, centre, gate, local: np.ndarray | None = None) -> _Pairs:
        """``_pairs`` for K poses, each the similarity (a, b) = scale (cos, sin) yaw and a
        centre; ``local``: the scan's samples moved (by the eaves), else its own. By
        coordinate, not as (K, N, 2): numpy gathers and strides rows of two several times
        slower than columns."""
        a, b = a[:, None], b[:, None]
        local = self.local if local is None else local
        lx, ly = local[:, 0], local[:, 1]
        x, y = a * lx - b * ly + centre[:, :1], b * lx + a * ly + centre[:, 1:]
        ok, jj = self.nearest.within_xy(x.ravel(), y.ravel(), gate)
        ok, jj = ok.reshape(x.shape), jj.reshape(x.shape)
        # the scan's normals turned by the heading, against the paired samples' normals
        nx, ny = self.scan.normal[:, 0], self.scan.normal[:, 1]
        rx, ry = self.ref_nx[jj], self.ref_ny[jj]
        ok &= ((a * nx - b * ny) * rx + (b * nx + a * ny) * ry) > self.cos_agree * np.hypot(a, b)
        return _Pairs(x, y, ok, jj, rx, ry)

    def refine_many(self, starts, gates=()) -> list[tuple[float, np.ndarray, float]]:
        """Point-to-line ICP from each (yaw, centre, scale) of ``starts`` through the shrinking
        ``gates``, all poses solved together (one set of array operations for the batch:
        a match refines some 30 poses, and one at a time the matcher spent most of its
        time in numpy's per-call overhead); each pose's result is what it alone gives.
        Each step solves the damped normal equations of the pairs' point-to-line
        residuals for (a, b, cx, cy), or rigidly for the heading change and (cx, cy)."""
        p = self.p
        yaw0 = np.radians([float(s[0]) for s in starts])
        scale0 = np.array([float(s[2]) for s in starts])
        pose = np.column_stack(
            [scale0 * np.cos(yaw0), scale0 * np.sin(yaw0), [np.asarray(s[1], float) for s in starts]]
        )
        active = np.ones(len(starts), bool)
        last_gate, before = None, pose.copy()
        w_all = self.scan.length_m
        for gate in gates:
            # settled: the same gate from the same pose pairs the same points again
            settled = (gate == last_gate) & (np.abs(pose - before).max(axis=1) < 1e-5)
            go = active & ~settled
            before = np.where(go[:, None], pose, before)
            last_gate = gate
            if not go.any():
                continue
            a, b, cx, cy = pose[go].T
            pairs = self._pairs_many(a, b, pose[go, 2:], gate)
            ok, j, nx, ny = pairs.ok, pairs.j, pairs.nx, pairs.ny
            few = ok.sum(axis=1) < 10
            idx = np.flatnonzero(go)
            active[idx[few]] = False
            keep = ~few
            if not keep.any():
                continue
            if not keep.all():
                idx, ok, j, nx, ny, a, b, cx, cy = (
                    idx[keep], ok[keep], j[keep], nx[keep], ny[keep], a[keep], b[keep], cx[keep], cy[keep]
                )  # fmt: skip
            loc = self.local
            w = np.where(ok, w_all, 0.0)  # (K, N): pairs outside the gate weigh nothing
            rows = np.stack(
                [
                    nx * loc[:, 0] + ny * loc[:, 1],
                    -nx * loc[:, 1] + ny * loc[:, 0],
                    nx,
                    ny,
                ],
                axis=-1,
            )
            rhs = self.ref_offset[j]
            # priors: stay near the current pose when a direction is unconstrained; scale near 1
            damp = 1e-3 * w.sum(axis=1)
            if not p.estimate_scale:
                # rigid: (a, b) = (cos, sin)(theta0 + d), linearized in d
                cols = np.stack(
                    [rows[..., 1] * a[:, None] - rows[..., 0] * b[:, None], rows[..., 2], rows[..., 3]], -1
                )
                target = rhs - (rows[..., 0] * a[:, None] + rows[..., 1] * b[:, None])
                weighted = cols * w[..., None]
                normal = weighted.transpose(0, 2, 1) @ cols + damp[:, None, None] * np.eye(3)
                right = (weighted.transpose(0, 2, 1) @ target[..., None])[..., 0] + damp[
                    :, None
                ] * np.column_stack([np.zeros_like(cx), cx, cy])
                sol = np.linalg.solve(normal, right[..., None])[..., 0]
                theta, fixed = np.arctan2(b, a) + sol[:, 0], np.hypot(a, b)  # the scale stays as given
                pose[idx] = np.column_stack(
                    [fixed * np.cos(theta), fixed * np.sin(theta), sol[:, 1], sol[:, 2]]
                )
                continue
            weighted = rows * w[..., None]
            normal = weighted.transpose(0, 2, 1) @ rows + damp[:, None, None] * np.eye(4)
            right = (weighted.transpose(0, 2, 1) @ rhs[..., None])[..., 0] + damp[:, None] * np.column_stack(
                [a, b, cx, cy]
            )
            # pull (a, b) towards the unit circle at the current heading, as if 0.1 m residuals
            u = np.column_stack([a, b]) / np.maximum(np.hypot(a, b), 1e-9)[:, None]
            wt2 = w.sum(axis=1) * (0.1 / p.scale_prior_sigma) ** 2
            normal[:, :2, :2] += wt2[:, None, None] * np.einsum("ki,kj->kij", u, u)
            right[:, :2] += wt2[:, None] * u
            pose[idx] = np.linalg.solve(normal, right[..., None])[..., 0]
        yaw = np.degrees(np.arctan2(pose[:, 1], pose[:, 0])) % 360
        scale = np.hypot(pose[:, 0], pose[:, 1])
        return [(float(yaw[k]), pose[k, 2:].copy(), float(scale[k])) for k in range(len(starts))]

    def inlier_shares(self, poses) -> np.ndarray:
        """``quality(...)[0]`` for each (yaw, centre, scale): the share of the outline's length
        on the map's, without the fit's information (which only the winner needs)."""
        yaw = np.radians([float(t[0]) for t in poses])
        scale = np.array([float(t[2]) for t in poses])
        centre = np.array([np.asarray(t[1], float) for t in poses])
        ok = self._pairs_many(scale * np.cos(yaw), scale * np.sin(yaw), centre, self.p.inlier_m).ok
        w = self.scan.length_m
        return (ok * w).sum(axis=1) / max(float(w.sum()), 1e-9)

    def split_disagreement(self, yaw, centre, scale) -> tuple[float, float, float]:
        """Refit each half of the inlier outline (split across its principal axis) from the
        pose, rigidly at the whole fit's scale, and compare: (position shift at the
        reference point m, heading shift deg, scale shift, 0 as the scale is held). Noise
        moves the halves a little; a fit that only one part of the outline supports, or
        that the parts pull apart, moves them a lot, and so does a wrong scale, which
        pulls the halves apart along the split. A half alone rarely fixes scale; let
        free, it trades scale for position and the halves disagree though the pose is
        right. The position shift counts only along directions both halves pin with at
        least ``support_min_m`` of wall: along one a half cannot see, its refit only
        wanders."""
        q, ok, _ = self._pairs(yaw, scale, centre, self.p.inlier_m)
        if ok.sum() < 40:
            return np.inf, np.inf, np.inf
        pts = q[ok] - q[ok].mean(axis=0)
        axis = np.linalg.eigh(pts.T @ pts)[1][:, -1]
        along = (q - q[ok].mean(axis=0)) @ axis
        poses, supports = [], []
        for half in (along < 0, along >= 0):
            sub = _Refiner(self.scan.subset(half), self.ref, self.p0, self.rigid_p, self)
            pose = sub.refine(yaw, centre, scale, gates=self.p.icp_gates_m[-3:])
            poses.append(pose)
            supports.append(sub.quality(*pose).support_xy)
        (ya, ca, sa), (yb, cb, sb) = poses
        shift = ca - cb
        for u in np.linalg.eigh(supports[0] + supports[1])[1].T:  # drop what a half cannot see
            if min(u @ supports[0] @ u, u @ supports[1] @ u) < self.p.support_min_m:
                shift = shift - (shift @ u) * u
        return float(np.hypot(*shift)), abs(wrap_deg(ya - yb)), abs(sa - sb)

    def valley_rival(self, yaw, centre, scale, score, grid) -> float:
        """How well (as a share of ``score``) the best pose found by refitting from
        ``valley_step_m`` either way along the weakest direction fits, if it settles more
        than half that step away: a long straight outline fits as well slid along itself."""
        weak = self.quality(yaw, centre, scale).weak_dir
        if weak is None or score <= 0:
            return 1.0
        best = 0.0
        starts = [(yaw, centre + sign * self.p.valley_step_m * weak, scale) for sign in (1.0, -1.0)]
        for y2, c2, s2 in self.refine_many(starts, gates=self.p.icp_gates_m[-4:]):
            if np.hypot(*(c2 - centre)) < self.p.valley_step_m / 2:
                continue  # it came back: the pose is a single well
            q2 = self.quality(y2, c2, s2).inlier * (1 - self.contradiction(y2, c2, s2, grid))
            best = max(best, q2 / score)
        return best

    def contradiction(
        self, yaw, centre, scale, grid: HeightGrid | None, eaves_m: float | None = None
    ) -> float:
        """Share of the map's roof edges, where the scan saw both sides, at which the scan's
        heights show no step: evidence against the pose that the outline alone misses.
        ``eaves_m``: where the roof ends beyond the map's wall lines (the refiner's own
        fitted eaves when None)."""
        if grid is None:
            return 0.0
        eaves = self.eaves_m if eaves_m is None else eaves_m
        ref = self.ref_sparse
        rot = _rot(-yaw)
        # the step is where the roof ends: the map's wall line pushed out by the fitted eaves
        p = self.p0 + (ref.xy_m + ref.normal * eaves - centre) @ rot.T / scale
        n = ref.normal @ rot.T
        _, in_max = grid.at(p - n * self.p.height_probe_m)
        out_min, out_max = grid.at(p + n * self.p.height_probe_m)
        seen = np.isfinite(in_max) & np.isfinite(out_min)
        if seen.sum() < 20:
            return 0.0
        with np.errstate(invalid="ignore"):  # unseen sides are +-inf; they are not counted
            step = (in_max - out_min > self.p.height_step_m) | (out_max - in_max > self.p.height_step_m)
        return float((seen & ~step).sum() / seen.sum())

    def quality(self, yaw, centre, scale) -> Quality:
        """How well the pose fits: the inlier share of the outline's length, the weakest
        eigenvalue of the normalized fit of x, y, yaw (and scale), the metres of wall that
        hold each horizontal direction, and the predicted 1-sigma of the pose. Kept per pose:
        the winner's is asked for by the refinement, the judging and the valley test."""
        key = (float(yaw), float(centre[0]), float(centre[1]), float(scale))
        if key not in self._qualities:
            self._qualities[key] = self._quality(yaw, centre, scale)
        return self._qualities[key]

    def _quality(self, yaw, centre, scale) -> Quality:
        q, ok, j = self._pairs(yaw, scale, centre, self.p.inlier_m)
        w = self.scan.length_m
        inlier = float(w[ok].sum() / max(w.sum(), 1e-9))
        if ok.sum() < 3:
            return Quality(inlier, 0.0)
        n = self.ref.normal[j[ok]]
        resid = np.einsum("ij,ij->i", n, q[ok] - self.ref.xy_m[j[ok]])
        arm = (q[ok] - centre) / self.p.lever_m
        cols = [n[:, 0], n[:, 1], n[:, 1] * arm[:, 0] - n[:, 0] * arm[:, 1]]
        if self.p.estimate_scale:  # a scale error about the reference point moves it too
            cols.append(np.einsum("ij,ij->i", n, arm))
        jac = np.column_stack(cols)
        info = (jac * w[ok, None]).T @ jac / w[ok].sum()
        support_m, support_xy = 0.0, np.zeros((2, 2))
        try:  # metres of outline holding each horizontal direction, heading (and scale) solved for
            support_xy = w[ok].sum() * np.linalg.inv(np.linalg.inv(info)[:2, :2])
            support_m = float(np.linalg.eigvalsh(support_xy)[0])  # the weakest
        except np.linalg.LinAlgError:
            support_m, support_xy = 0.0, np.zeros((2, 2))
        _, vecs = np.linalg.eigh(info[:2, :2])
        # predicted 1-sigma of the reference point and heading: residuals of one wall are
        # correlated, so the outline counts as one observation per correlation_m of length
        var_r = float(np.sum(w[ok] * resid**2) / w[ok].sum())
        n_eff = max(float(w[ok].sum()) / self.p.correlation_m, 1.0)
        sigma = (np.inf, np.inf)
        try:
            cov = var_r * np.linalg.inv(info) / n_eff
            # (rounding can make a near-singular one's variances negative)
            var_xy, var_yaw = max(np.linalg.eigvalsh(cov[:2, :2])[-1], 0.0), max(cov[2, 2], 0.0)
            sigma = (float(np.sqrt(var_xy)), float(np.degrees(np.sqrt(var_yaw) / self.p.lever_m)))
        except np.linalg.LinAlgError:
            pass
        constraint = float(np.linalg.eigvalsh(info)[0])
        return Quality(inlier, constraint, support_m, support_xy, vecs[:, 0], *sigma)


def _distinct(a_yaw, a_centre, b_yaw, b_centre, p: MatchParams) -> bool:
    dyaw = abs(wrap_deg(a_yaw - b_yaw))
    return dyaw > p.distinct_deg or float(np.hypot(*(a_centre - b_centre))) > p.distinct_m


@dataclass(frozen=True)
class Fit:
    """One refined pose and how well it explains the scan's outline: ``score`` is the share
    of the outline on the map's less where the raw heights contradict the map's edges."""

    score: float
    yaw_deg: float
    centre_m: np.ndarray  # where the scan's reference point lands in the map
    scale: float
    hypothesis: _Hypothesis  # the correlation peak it was refined from
    inlier: float = float("nan")
    constraint: float = float("nan")
    against: float = float("nan")  # the share of the map's edges seen that the heights contradict
    eaves: Eaves | None = None  # fitted at this pose; its offset taken out of the outline where it applies
    eaves_applied: bool = False

    @property
    def pose(self) -> tuple[float, np.ndarray, float]:
        return self.yaw_deg, self.centre_m, self.scale

    def distinct_from(self, yaw_deg: float, centre_m: np.ndarray, p: MatchParams) -> bool:
        return _distinct(self.yaw_deg, self.centre_m, yaw_deg, centre_m, p)


@dataclass(frozen=True)
class _Judged:
    """The pose the verdict is on, and the fit it came from (similarity, or rigid where
    the outline cannot fix scale)."""

    fit: Fit
    judge: _Refiner
    quality: Quality
    scale_observed: bool
    scale_spread_m: float = 0.0  # how far apart the poses of equally good scales lie
    scale_spread_deg: float = 0.0


def match_fast(
    scan: OrientedEdges,
    ref: OrientedEdges,
    prior_m,
    search_radius_m: float,
    reference_cloud_m=None,
    params: MatchParams = MatchParams(),
    scan_heights: HeightGrid | None = None,
    lookup: NearestSample | None = None,
) -> MatchResult:
    """Best similarity (x, y, yaw, scale) placing the scan's outline on the map's.

    ``reference_cloud_m`` is the point of the scan that should land within
    ``search_radius_m`` of ``prior_m`` (``localize`` gives where the LiDAR was, or the
    middle of the scan; the outline's centre if not given). ``ref`` must cover the
    prior's surroundings by the search radius plus the scan's extent; ``lookup`` is
    ``map_lookup(ref, params)`` if it was built beforehand. The stages are the module
    docstring's: ``_hypotheses`` (1, 2), ``_refined`` and ``_judged`` (3), ``_verdict`` (4).
    """
    p = params
    if len(scan) < 10 or len(ref) < 10:
        return rejected("too little outline to match")
    prior = np.asarray(prior_m, float)[:2]
    p0 = np.asarray(reference_cloud_m, float)[:2] if reference_cloud_m is not None else scan.xy_m.mean(axis=0)
    chosen, surfaces = _hypotheses(scan, ref, prior, p0, search_radius_m, p)
    if not chosen:
        return rejected("the scan does not fit in the search window")
    fine = _Refiner(scan, ref, p0, p, lookup=lookup)
    refined, finals = _refined(scan, ref, p0, p, fine, chosen, scan_heights)
    best = finals[0]
    judged_scan, judge = scan, fine
    if best.eaves_applied:  # judged on the outline without the eaves, as it was scored
        judged_scan, judge = _without_eaves(scan, ref, p0, p, fine, best.eaves.offset_m)
    judged = _judged(judged_scan, ref, p0, p, judge, best, scan_heights)
    fit = judged.fit
    rivals = [(r.score, r.yaw_deg, r.centre_m) for r in finals[1:]]
    rivals += [(r.score, r.yaw_deg, r.centre_m) for r in refined[p.fine_refine_top :]]
    second = max((q for q, y, c in rivals if _distinct(y, c, fit.yaw_deg, fit.centre_m, p)), default=0.0)
    surf, valid = surfaces[finals[0].hypothesis.yaw_deg]
    result = _verdict(judged, finals[0].hypothesis.score, float(surf[valid].mean()), second, prior,
                      search_radius_m, p0, scan.total_m, p, scan_heights)  # fmt: skip
    eaves = best.eaves if best.eaves is not None else Eaves(float("nan"), float("nan"), 0)
    return replace(
        result, eaves_m=eaves.offset_m, eaves_sigma_m=eaves.sigma_m, eaves_applied=best.eaves_applied
    )


# the joint fit of pose and eaves starts wide enough for the offset, then narrows
EAVES_GATES_M = (0.7, 0.7, 0.5, 0.5, 0.35, 0.3, 0.3)


@dataclass(frozen=True)
class Eaves:
    """The scan's roof outline against the map's wall lines, along the map's normals
    (outward positive): the median offset of the pairs and its 1-sigma."""

    offset_m: float
    sigma_m: float
    pairs: int

    def applies(self, p: MatchParams) -> bool:
        return (
            np.isfinite(self.offset_m)
            and abs(self.offset_m) > p.eaves_sigmas * self.sigma_m
            and abs(self.offset_m) <= p.eaves_max_m
        )


def fitted_eaves(judge: _Refiner, pose, p: MatchParams) -> Eaves:
    """The offset at ``pose``: the median of the signed point-to-line distances of the
    pairs within ``eaves_gate_m``; its sigma from their spread (1.4826 MAD, times 1.25
    for a median) over the independent stretches of outline (one per ``correlation_m``)."""
    yaw, centre, scale = pose
    r = np.radians(yaw)
    pairs = judge._pairs_many(
        np.array([scale * np.cos(r)]), np.array([scale * np.sin(r)]), np.asarray(centre, float)[None, :2],
        p.eaves_gate_m,
    )  # fmt: skip
    ok = pairs.ok[0]
    if ok.sum() < 10:
        return Eaves(float("nan"), float("inf"), int(ok.sum()))
    j = pairs.j[0][ok]
    d = (pairs.x[0][ok] * pairs.nx[0][ok] + pairs.y[0][ok] * pairs.ny[0][ok]) - judge.ref_offset[j]
    offset = float(np.median(d))
    n_independent = max(1.0, float(judge.scan.length_m[ok].sum()) / p.correlation_m)
    sigma = 1.25 * 1.4826 * float(np.median(np.abs(d - offset))) / np.sqrt(n_independent)
    return Eaves(offset, sigma, int(ok.sum()))


def _eaves_taken_out(judge: _Refiner, pose, offset_m: float, p: MatchParams):
    """(offset, pose): point-to-line ICP that solves for the eaves with the pose, from
    ``offset_m``, through ``EAVES_GATES_M``. Fitted one after the other, the scale took up
    part of the offset at each refit (some 0.7 of it, on Delft's patches) and the two took
    five to eight rounds to part; together they part in one. The unknowns are (a, b) =
    scale (cos, sin) yaw, the centre and the offset d of the scan's outline along its own
    normals; a pair's residual is n . (M (x - d n_s) + c) - n . m, linear in all but the
    product of d with (a, b), which each step takes at the current pose. The same priors as
    ``_Refiner.refine_many``: a little damping, and the scale near 1."""
    yaw, centre, scale = pose
    a, b = scale * np.cos(np.radians(yaw)), scale * np.sin(np.radians(yaw))
    cx, cy, d = float(centre[0]), float(centre[1]), float(offset_m)
    ns, w_all = judge.scan.normal, judge.scan.length_m
    for gate in EAVES_GATES_M:
        loc = judge.local - d * ns
        pairs = judge._pairs_many(np.array([a]), np.array([b]), np.array([[cx, cy]]), gate, loc)
        ok, j, rx, ry = pairs.ok[0], pairs.j[0], pairs.nx[0], pairs.ny[0]
        if ok.sum() < 10:
            break
        turned_x, turned_y = a * ns[:, 0] - b * ns[:, 1], b * ns[:, 0] + a * ns[:, 1]
        w = np.where(ok, w_all, 0.0)
        rows = np.column_stack(
            [
                rx * loc[:, 0] + ry * loc[:, 1],
                -rx * loc[:, 1] + ry * loc[:, 0],
                rx,
                ry,
                -(rx * turned_x + ry * turned_y),
            ]
        )
        rhs = judge.ref_offset[j]
        weighted = rows * w[:, None]
        damp = 1e-3 * w.sum()
        normal = weighted.T @ rows + damp * np.eye(5)
        right = weighted.T @ rhs + damp * np.array([a, b, cx, cy, 0.0])
        u = np.array([a, b]) / max(float(np.hypot(a, b)), 1e-9)
        wt2 = w.sum() * (0.1 / p.scale_prior_sigma) ** 2
        normal[:2, :2] += wt2 * np.outer(u, u)
        right[:2] += wt2 * u
        a, b, cx, cy, step = np.linalg.solve(normal, right)
        d = float(np.clip(d + step, -p.eaves_max_m, p.eaves_max_m))
    yaw = float(np.degrees(np.arctan2(b, a)) % 360)
    return d, (yaw, np.array([cx, cy]), float(np.hypot(a, b)))


def _without_eaves(scan, ref, p0, p: MatchParams, fine: _Refiner, offset_m: float):
    """(outline, refiner): the scan's outline moved in by the eaves, and a refiner that
    looks for the heights' steps where the roofs end."""
    moved = scan.pushed_out(-offset_m)
    judge = _Refiner(moved, ref, p0, p, fine)
    judge.eaves_m = offset_m
    return moved, judge


def _final_fit(scan, ref, p0, p: MatchParams, fine: _Refiner, pose, hypothesis, scan_heights) -> Fit:
    """One of the best hypotheses, fitted and scored as it will be judged: where its own
    eaves are clear (``Eaves.applies``) they are taken out of the outline first, so a right
    pose is not scored down for eaves the map does not draw (its inliers beyond the gate,
    its heights' steps beyond the wall lines)."""
    eaves = fitted_eaves(fine, pose, p)
    judge, applied = fine, p.fit_eaves and eaves.applies(p)
    if applied:
        offset, pose = _eaves_taken_out(fine, pose, eaves.offset_m, p)
        _, judge = _without_eaves(scan, ref, p0, p, fine, offset)
        pose = judge.refine(*pose, gates=p.icp_gates_m[-1:])
        eaves = replace(fitted_eaves(judge, pose, p), offset_m=offset)  # its sigma where it ended
    yaw, centre, scale = pose
    q = judge.quality(yaw, centre, scale)
    against = judge.contradiction(yaw, centre, scale, scan_heights)
    score = q.inlier * (1 - against)
    return Fit(score, yaw, centre, scale, hypothesis, q.inlier, q.constraint, against, eaves, applied)


def _hypotheses(scan, ref, prior, p0, search_radius_m, p: MatchParams):
    """Stages 1 and 2: the best distinct (heading, position) peaks of the correlations of
    the scan's outline with the map's, and each heading's surface (for r_pa)."""
    res = p.coarse_resolution_m
    extent = float(np.max(row_norm(scan.xy_m - p0)))
    half = search_radius_m + extent + 3 * res
    mframe = RasterFrame.covering((prior[0] - half, prior[1] - half, prior[0] + half, prior[1] + half), res)
    sigma_px = p.blur_sigma_m / res
    line_peak = res / (np.sqrt(2 * np.pi) * sigma_px)  # a blurred line of unit density
    # where two roofs meet at a step, their samples face each other a tenth of a metre
    # apart and would cancel in the sum of e^{i phi}: the correlation sees the taller roof's
    # edge (the one a LiDAR above always sees: it is the occluder); ICP pairs with both
    coarse_ref = ref.subset(~ref.below_step) if ref.below_step is not None else ref
    m_img = cv2.GaussianBlur(_complex_image(coarse_ref, mframe), (0, 0), sigma_px) / line_peak
    # overlaps once
    re, im = m_img[..., 0], m_img[..., 1]
    m_img = (m_img / np.maximum(np.sqrt(re * re + im * im), 1.0)[..., None]).astype(np.float32)
    spectrum = _MapSpectrum(m_img)
    r2 = search_radius_m * search_radius_m

    def template(yaw: float):
        """(template frame, template image) of the scan turned by ``yaw``, its reference
        point at the origin; None if it does not fit in the map's."""
        rot = _rot(yaw)
        xy, normal = scan.xy_m @ rot.T - rot @ p0, scan.normal @ rot.T
        tframe = RasterFrame.covering((*column_min(xy), *column_max(xy)), res, margin_px=1)
        t_img = _complex_raster(xy, normal, scan.length_m, tframe)
        fits = t_img.shape[0] <= m_img.shape[0] and t_img.shape[1] <= m_img.shape[1]
        return (tframe, t_img) if fits else None

    def peaks(yaw, tframe, surf):
        """The heading's surface over the search disc and its best peaks, or None."""
        # result (row v, col u): the template's origin pixel lands on the map at t0 + (u, -v) res
        t0 = np.array([mframe.x_min_m - tframe.x_min_m, mframe.y_max_m - tframe.y_max_m])
        dx = t0[0] + np.arange(surf.shape[1]) * res - prior[0]
        dy = t0[1] - np.arange(surf.shape[0]) * res - prior[1]
        # the search disc's box and, for the peaks' 5 x 5 dilation, 2 pixels around it
        cols = np.flatnonzero(np.abs(dx) <= search_radius_m)
        rows = np.flatnonzero(np.abs(dy) <= search_radius_m)
        if not len(cols) or not len(rows):
            return None
        c0, c1 = max(cols[0] - 2, 0), cols[-1] + 3
        r0, r1 = max(rows[0] - 2, 0), rows[-1] + 3
        valid = dx[None, c0:c1] ** 2 + dy[r0:r1, None] ** 2 <= r2
        if not valid.any():
            return None
        surf = (surf[r0:r1, c0:c1] / scan.total_m).astype(np.float32)
        return (surf, valid), _surface_peaks(surf, valid, p.peaks_per_yaw, t0, res, (c0, r0))

    found = {}  # yaw: ((surface, valid), [(score, centre)])
    tried: set[float] = set()

    def search(yaws) -> None:
        if not yaws:
            return
        tried.update(yaws)
        made = [(yaw, t) for yaw in yaws if (t := template(yaw)) is not None]
        surfs = spectrum.correlations([t[1] for _, t in made])
        for (yaw, (tframe, _)), surf in zip(made, surfs, strict=True):
            if (seen := peaks(yaw, tframe, surf)) is not None:
                found[yaw] = seen

    # each candidate heading first; then around the yaw_local_top best of them (by their
    # best peak) at yaw_local_deg
    candidates = [round(c % 360, 3) for c in yaw_candidates(scan, ref, p)]
    search(sorted(set(candidates)))
    best = sorted(
        (c for c in dict.fromkeys(candidates) if c in found and found[c][1]), key=lambda c: -found[c][1][0][0]
    )[: p.yaw_local_top]
    search(sorted({round((c + d) % 360, 3) for c in best for d in p.yaw_local_deg} - tried))
    surfaces = {yaw: found[yaw][0] for yaw in sorted(found)}
    hyps = [_Hypothesis(score, yaw, centre) for yaw in sorted(found) for score, centre in found[yaw][1]]
    hyps.sort(key=lambda h: -h.score)
    chosen: list[_Hypothesis] = []
    for h in hyps:
        if all(_distinct(h.yaw_deg, h.centre_m, c.yaw_deg, c.centre_m, p) for c in chosen):
            chosen.append(h)
        if len(chosen) == p.hypotheses:
            break
    return chosen, surfaces


def _refined(scan, ref, p0, p: MatchParams, fine: _Refiner, chosen, scan_heights):
    """Stage 3: every hypothesis refined on a sparser outline, best first; then the
    ``fine_refine_top`` best again on the full one, with their quality (best first)."""
    sparse = scan.subset(np.arange(len(scan)) % p.icp_sparse_every == 0)
    sparse = OrientedEdges(sparse.xy_m, sparse.normal, sparse.length_m * p.icp_sparse_every)
    coarse = _Refiner(sparse, ref, p0, p, fine)

    def sparse_fits(starts) -> list[Fit]:  # [(hypothesis, start scale)], scored by inlier share
        poses = coarse.refine_many(
            [(h.yaw_deg, h.centre_m, s0) for h, s0 in starts], gates=p.icp_gates_m[:-3]
        )
        shares = coarse.inlier_shares(poses)
        return [
            Fit(float(q), y, c, sc, h) for q, (y, c, sc), (h, _) in zip(shares, poses, starts, strict=True)
        ]

    refined = sorted(sparse_fits([(h, 1.0) for h in chosen]), key=lambda r: -r.score)
    if p.estimate_scale:
        # ICP's shrinking gates lock onto the middle of the outline; an outline off in scale
        # by 8 % is off by 1.6 m at 20 m, so the best hypotheses start from other scales too
        top, k = refined[: p.fine_refine_top], len(p.scale_starts)
        again = sparse_fits([(r.hypothesis, s0) for r in top for s0 in p.scale_starts])
        for i, r in enumerate(top):
            refined[i] = max([r, *again[i * k : (i + 1) * k]], key=lambda t: t.score)
        refined.sort(key=lambda r: -r.score)
    # a hypothesis's score: its outline's share on the map's, less where the raw heights
    # contradict the map's edges
    refined = [replace(r, score=r.score * (1 - fine.contradiction(*r.pose, scan_heights))) for r in refined]
    refined.sort(key=lambda r: -r.score)
    best = refined[: p.fine_refine_top]
    finals = []
    for (yaw, centre, scale), r in zip(
        fine.refine_many([r.pose for r in best], gates=p.icp_gates_m[-3:]), best, strict=True
    ):
        finals.append(_final_fit(scan, ref, p0, p, fine, (yaw, centre, scale), r.hypothesis, scan_heights))
    finals.sort(key=lambda r: -r.score)
    return refined, finals


def _judged(scan, ref, p0, p: MatchParams, fine: _Refiner, best: Fit, scan_heights) -> _Judged:
    """The winner as it will be judged. Where the outline cannot fix scale and position
    together (one corner, say) it is fitted rigidly at scale 1: at the outline the pose
    stays right, away from it a scale error grows. The fits at the sweep's other scales
    that explain the outline nearly as well must put the pose close by, or an unseen scale
    error moves it. (The best-scoring scale is no estimate: a wrong scale often catches
    more map edges within the gate; on seeds 0-3199 picking it made two false acceptances.)"""
    scale_observed = p.estimate_scale and best.constraint >= p.scale_constraint_min
    if not p.estimate_scale or scale_observed:
        return _Judged(best, fine, fine.quality(*best.pose), scale_observed)
    rigid = _Refiner(scan, ref, p0, fine.rigid_p, fine)
    yaw, centre, scale = rigid.refine(best.yaw_deg, best.centre_m, 1.0, gates=p.icp_gates_m[-4:])
    quality = rigid.quality(yaw, centre, scale)
    against = rigid.contradiction(yaw, centre, scale, scan_heights)
    base_score = quality.inlier * (1 - against)
    u = p.scale_uncertainty
    middle = np.average(scan.xy_m, axis=0, weights=scan.length_m) - p0
    sweep = (1 - u, 1 - u / 2, 1 + u / 2, 1 + u)
    # each starts with the outline's middle where the fit at scale 1 put it
    starts = [(yaw, centre + (1 - s0) * _rot(yaw) @ middle, s0) for s0 in sweep]
    swept = rigid.refine_many(starts, gates=p.icp_gates_m[-5:])
    spread_m, spread_deg = 0.0, 0.0
    for (y_s, c_s, s_s), share in zip(swept, rigid.inlier_shares(swept), strict=True):
        q_s = share * (1 - rigid.contradiction(y_s, c_s, s_s, scan_heights))
        if q_s >= p.scale_sweep_ratio * base_score:
            spread_m = max(spread_m, float(np.hypot(*(c_s - centre))))
            spread_deg = max(spread_deg, abs(wrap_deg(y_s - yaw)))
    fit = Fit(base_score, yaw, centre, scale, best.hypothesis, quality.inlier, quality.constraint, against)
    return _Judged(fit, rigid, quality, False, spread_m, spread_deg)


def _verdict(
    judged: _Judged,
    peak: float,
    surface_mean: float,
    second: float,
    prior,
    search_radius_m: float,
    p0,
    outline_m: float,
    p: MatchParams,
    scan_heights,
) -> MatchResult:
    """Stage 4: every acceptance test on the judged pose, the dearer ones (the halves'
    agreement, the valley) only for a pose that passed the rest."""
    fit, q = judged.fit, judged.quality
    yaw, centre, scale, score, inlier, against = (
        fit.yaw_deg, fit.centre_m, fit.scale, fit.score, fit.inlier, fit.against
    )  # fmt: skip
    support_m, spread_m, spread_deg = q.support_m, judged.scale_spread_m, judged.scale_spread_deg
    r_pa = (peak - surface_mean) / peak if peak > 0 else 0.0
    r_fspd = (score - second) / score if score > 0 else 0.0
    window_m = float(np.hypot(*(centre - prior)))
    checks = _first_checks(fit, support_m, spread_m, spread_deg, r_pa, r_fspd, window_m, search_radius_m, p)
    evidence = {
        "r_pa": r_pa,
        "r_fspd": r_fspd,
        "outline_m": outline_m,
        "inlier": inlier,
        "score": score,
        "constraint": fit.constraint,
        "support_m": support_m,
        "contradiction": against,
        "scale": scale,
        "window_m": window_m,
        "scale_observed": float(judged.scale_observed),
        "scale_spread_m": spread_m,
        "scale_spread_deg": spread_deg,
    }
    if all(ok for ok, _ in checks):  # the dearer checks only for a pose that passed the rest
        checks += _dearer_checks(judged, evidence, p, scan_heights)
    failed = [why for ok, why in checks if not ok]
    confidence = float(
        np.clip(inlier * min(1.0, r_fspd / 0.5) * min(1.0, support_m / (2 * p.support_min_m)), 0, 1)
    )
    t = centre - scale * _rot(yaw) @ p0
    return MatchResult(
        float(t[0]),
        float(t[1]),
        float(yaw % 360),
        float(r_pa),
        float(r_fspd),
        not failed,
        float(peak),
        confidence,
        scale=float(scale),
        inlier_fraction=inlier,
        constraint=fit.constraint,
        support_m=support_m,
        contradiction=against,
        scale_observed=bool(judged.scale_observed),
        sigma_xy_m=q.sigma_xy_m,
        sigma_yaw_deg=q.sigma_yaw_deg,
        reason="; ".join(failed) if failed else "accepted",
        evidence=evidence,
    )


def _first_checks(fit: Fit, support_m, spread_m, spread_deg, r_pa, r_fspd, window_m, search_radius_m, p):
    """The acceptance tests on what the fit has measured: [(passed, why not)]."""
    scale, score, inlier, against = fit.scale, fit.score, fit.inlier, fit.against
    return [
        (r_pa >= p.r_pa_min, f"r_pa {r_pa:.0%} < {p.r_pa_min:.0%}"),
        (
            r_fspd >= p.r_fspd_min,
            f"r_fspd {r_fspd:.0%} < {p.r_fspd_min:.0%} (an alternative fits nearly as well)",
        ),
        (inlier >= p.inlier_min, f"only {inlier:.0%} of the scan's outline lies on the map's"),
        (score >= p.score_min, f"net of contradictions only {score:.0%} of the outline is explained"),
        (
            support_m >= p.support_min_m,
            f"the outline does not pin the pose ({support_m:.1f} m of it holds the weakest direction)",
        ),
        (
            against <= p.contradiction_max,
            f"the scan's heights show no step at {against:.0%} of the map's edges it saw",
        ),
        (abs(scale - 1) <= p.scale_max_error, f"scale {scale:.3f} is implausible"),
        (
            spread_m <= p.scale_spread_max_m and spread_deg <= p.scale_spread_max_deg,
            f"the outline cannot fix scale, and scales that fit as well move the pose {spread_m:.1f} m"
            f" and turn it {spread_deg:.1f} deg",
        ),
        (window_m <= search_radius_m + p.window_slack_m, "the refined pose left the search window"),
    ]


def _dearer_checks(judged: _Judged, evidence: dict, p: MatchParams, scan_heights) -> list:
    """The outline's two halves refitted apart must agree; no pose along the weakest
    direction may fit nearly as well. Both refit, so they run last; each adds its evidence."""
    fit, judge = judged.fit, judged.judge
    yaw, centre, scale = fit.pose
    d_m, d_deg, d_scale = judge.split_disagreement(yaw, centre, scale)
    evidence.update(split_m=d_m, split_deg=d_deg, split_scale=d_scale)
    rival = judge.valley_rival(yaw, centre, scale, fit.score, scan_heights)
    evidence["valley_rival"] = rival
    return [
        (
            d_m <= p.split_max_m and d_deg <= p.split_max_deg and d_scale <= p.split_max_scale,
            f"the outline's two halves disagree by {d_m:.2f} m, {d_deg:.2f} deg, scale {d_scale:.3f}",
        ),
        (
            rival < p.valley_ratio_max,
            f"a pose {p.valley_step_m:g} m along the weakest direction fits {rival:.0%} as well",
        ),
    ]
