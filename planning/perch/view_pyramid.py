"""Does the view pyramid from a perching point to an FOI meet a building face? (sec. 3.4.2)

The pyramid (apex at the camera, base the FOI) and a face are both convex, so they are
disjoint exactly when some axis separates their projections (separating-axis theorem):
the pyramid's five face normals, the face's normal, and the cross products of their
edges. This is the exact form of the thesis's pyramid-face / face-face intersection
check, batched over (point, face) pairs. Cheap axes run first on every pair; the edge
cross products only on the pairs still undecided.

Contact within ``TOUCH_M`` (a v-FOI lying on its own façade, a wall that ends at the
FOI's edge) is not an obstruction.
"""

from __future__ import annotations

import numpy as np

TOUCH_M = 1e-6
CHUNK = 16384


def _separated(axes: np.ndarray, pyr: np.ndarray, quad: np.ndarray) -> np.ndarray:
    """(N, A, 3) axes, (N, 5, 3) and (N, 4, 3) vertices -> (N,) separated by some axis."""
    norm = np.linalg.norm(axes, axis=2, keepdims=True)
    valid = norm[..., 0] > 1e-12
    axes = axes / np.where(norm > 1e-12, norm, 1.0)
    pp = np.einsum("nak,nvk->nav", axes, pyr)
    qq = np.einsum("nak,nvk->nav", axes, quad)
    sep = (pp.max(axis=2) < qq.min(axis=2) + TOUCH_M) | (qq.max(axis=2) < pp.min(axis=2) + TOUCH_M)
    return np.any(sep & valid, axis=1)


def pyramids_meet_faces(apex: np.ndarray, corners: np.ndarray, quads: np.ndarray) -> np.ndarray:
    """For pairs (camera ``apex[k]``, face ``quads[k]``), does the pyramid to ``corners`` meet it?"""
    out = np.zeros(len(apex), bool)
    base_edges = np.roll(corners, -1, axis=0) - corners  # (4, 3)
    base_normal = np.cross(base_edges[0], base_edges[1])
    for start in range(0, len(apex), CHUNK):
        sl = slice(start, start + CHUNK)
        c = apex[sl]
        q = quads[sl]
        n = len(c)
        pyr = np.concatenate([c[:, None, :], np.broadcast_to(corners, (n, 4, 3))], axis=1)
        lateral = corners[None, :, :] - c[:, None, :]  # (n, 4, 3) apex -> corner
        lat_normals = np.cross(lateral, np.roll(lateral, -1, axis=1))
        q_edges = np.roll(q, -1, axis=1) - q
        q_normal = np.cross(q_edges[:, 0], q_edges[:, 1])
        q_normal = np.where(
            (np.linalg.norm(q_normal, axis=1) > 1e-12)[:, None],
            q_normal,
            np.cross(q_edges[:, 1], q_edges[:, 2]),
        )
        cheap = np.concatenate(
            [lat_normals, np.broadcast_to(base_normal, (n, 1, 3)), q_normal[:, None, :]], axis=1
        )
        undecided = ~_separated(cheap, pyr, q)
        if not undecided.any():
            continue
        idx = np.flatnonzero(undecided)
        pyr_edges = np.concatenate([lateral[idx], np.broadcast_to(base_edges, (len(idx), 4, 3))], axis=1)
        cross = np.cross(pyr_edges[:, :, None, :], q_edges[idx][:, None, :3, :]).reshape(len(idx), -1, 3)
        hit = ~_separated(cross, pyr[idx], q[idx])
        out[start + idx[hit]] = True
    return out
