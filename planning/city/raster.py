"""The offline map as images at a fixed resolution (thesis sec. 4.4-4.5): footprints filled,
opened (sec. 4.5.5) and reduced to their one-pixel contours.

``RasterFrame`` is the single pixel convention of Vantage (north up: column grows with
x, row grows southward), shared by the map raster and the contour image of a scan, so
a match in pixels converts to metres the same way on both sides.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import shapely

from planning.city.model import City


@dataclass(frozen=True)
class RasterFrame:
    """Pixel (row, col) centre <-> metric (x, y): x = x_min + (col + 0.5) r, y = y_max - (row + 0.5) r."""

    x_min_m: float
    y_max_m: float
    resolution_m: float
    shape: tuple[int, int]  # rows, cols

    @classmethod
    def covering(
        cls, bounds_m: tuple[float, float, float, float], resolution_m: float, margin_px: int = 2
    ) -> RasterFrame:
        xmin, ymin, xmax, ymax = bounds_m
        cols = int(np.ceil((xmax - xmin) / resolution_m)) + 2 * margin_px
        rows = int(np.ceil((ymax - ymin) / resolution_m)) + 2 * margin_px
        return cls(
            xmin - margin_px * resolution_m, ymax + margin_px * resolution_m, resolution_m, (rows, cols)
        )

    def to_pixel(self, xy_m: np.ndarray) -> np.ndarray:
        """(N, 2) metres -> (N, 2) float (col, row) pixel coordinates (OpenCV's x, y)."""
        xy = np.asarray(xy_m, float)
        return np.column_stack(
            [
                (xy[:, 0] - self.x_min_m) / self.resolution_m - 0.5,
                (self.y_max_m - xy[:, 1]) / self.resolution_m - 0.5,
            ]
        )

    def to_metric(self, colrow: np.ndarray) -> np.ndarray:
        cr = np.asarray(colrow, float)
        return np.column_stack(
            [
                self.x_min_m + (cr[:, 0] + 0.5) * self.resolution_m,
                self.y_max_m - (cr[:, 1] + 0.5) * self.resolution_m,
            ]
        )


def _fixed(points: np.ndarray) -> np.ndarray:
    """OpenCV draws with sub-pixel precision given fixed-point coordinates (4 fraction bits)."""
    return np.round(points * 16).astype(np.int32)


def frame_box(frame: RasterFrame) -> shapely.Polygon:
    """The metric rectangle a frame covers."""
    return shapely.box(
        frame.x_min_m,
        frame.y_max_m - frame.shape[0] * frame.resolution_m,
        frame.x_min_m + frame.shape[1] * frame.resolution_m,
        frame.y_max_m,
    )


def footprint_image(city: City, frame: RasterFrame, opening_px: int = 1) -> np.ndarray:
    """Filled footprints (uint8 0/1), morphologically opened by a (2k+1)^2 square."""
    img = np.zeros(frame.shape, np.uint8)
    idx = city.tree.query(frame_box(frame), predicate="intersects")
    exteriors, holes = [], []
    for poly in city.footprints[idx]:
        exteriors.append(_fixed(frame.to_pixel(np.asarray(poly.exterior.coords)[:, :2])))
        holes.extend(_fixed(frame.to_pixel(np.asarray(r.coords)[:, :2])) for r in poly.interiors)
    if exteriors:
        cv2.fillPoly(img, exteriors, 1, lineType=cv2.LINE_8, shift=4)
    if holes:
        cv2.fillPoly(img, holes, 0, lineType=cv2.LINE_8, shift=4)
    if opening_px > 0:
        kernel = np.ones((2 * opening_px + 1, 2 * opening_px + 1), np.uint8)
        img = cv2.morphologyEx(img, cv2.MORPH_OPEN, kernel)
    return img


GROUND_TOP_M = -1e6  # the 'top' of open ground in a label image


def footprint_labels(city: City, frame: RasterFrame, opening_px: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """(label image, top height per label): each pixel holds the id (1-based) of the highest
    footprint over it, 0 for open ground; ``tops[0]`` is -inf. The union of footprints is
    opened as in sec. 4.5.5, so slivers under the kernel do not make edges."""
    labels = np.zeros(frame.shape, np.int32)
    idx = city.tree.query(frame_box(frame), predicate="intersects")
    tops = city.top_m[idx]
    order = np.argsort(tops, kind="stable")
    # every ring's pixels at once (shapely's array functions), then one fill per footprint:
    # the loop is only OpenCV's fills, which hold no GIL, so it runs beside a check's work
    polys = city.footprints[idx[order]]
    rings, ring_poly = shapely.get_rings(polys, return_index=True)
    coords, ring_of = shapely.get_coordinates(rings, return_index=True)
    pixels = _fixed(frame.to_pixel(coords))
    ring_ends = np.searchsorted(ring_of, np.arange(1, len(rings)))
    per_ring = np.split(pixels, ring_ends)
    poly_ends = np.searchsorted(ring_poly, np.arange(1, len(polys) + 1))
    first = 0
    for label, end in enumerate(poly_ends, start=1):
        if end > first:  # (an empty footprint has no ring)
            cv2.fillPoly(labels, per_ring[first:end], label, shift=4)
        first = end
    if opening_px > 0:
        kernel = np.ones((2 * opening_px + 1, 2 * opening_px + 1), np.uint8)
        labels[cv2.morphologyEx((labels > 0).astype(np.uint8), cv2.MORPH_OPEN, kernel) == 0] = 0
    return labels, np.concatenate([[GROUND_TOP_M], tops[order]])


def contour_image(filled: np.ndarray) -> np.ndarray:
    """The one-pixel inner boundary of a filled binary image."""
    eroded = cv2.erode(filled, np.ones((3, 3), np.uint8), borderType=cv2.BORDER_CONSTANT, borderValue=0)
    return (filled & (1 - eroded)).astype(np.uint8)


def map_contours(city: City, bounds_m, resolution_m: float = 0.1, opening_px: int = 1):
    """(contour image, frame) of the map's footprints inside ``bounds_m``."""
    frame = RasterFrame.covering(bounds_m, resolution_m)
    return contour_image(footprint_image(city, frame, opening_px)), frame
