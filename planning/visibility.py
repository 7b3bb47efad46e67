"""Batched line-of-sight queries against the city mesh (Open3D RaycastingScene).

The independent check of every planner that reasons about sight lines geometrically: it
shares no code with them but the mesh.
"""

from __future__ import annotations

import numpy as np

from planning.city.mesh import TriangleMesh

try:  # Open3D needs libusb-1.0.so.0 at import; say so instead of a bare ImportError
    import open3d as o3d
except OSError as exc:  # pragma: no cover - depends on the machine
    raise ImportError(
        f"Open3D could not load a system library ({exc}); install it with: apt-get install -y libusb-1.0-0"
    ) from exc


class SightLines:
    """Answers "is the straight segment from a to b clear of every building?" in batches."""

    def __init__(self, mesh: TriangleMesh) -> None:
        self.scene = o3d.t.geometry.RaycastingScene()
        self.scene.add_triangles(
            o3d.core.Tensor(mesh.vertices.astype(np.float32)),
            o3d.core.Tensor(mesh.triangles.astype(np.uint32)),
        )

    def first_hit_m(self, origins: np.ndarray, directions: np.ndarray) -> np.ndarray:
        """Distance along each unit ``direction`` to the first surface (inf if none)."""
        rays = np.empty((len(origins), 6), np.float32)
        rays[:, :3], rays[:, 3:] = origins, directions
        return self.cast(rays).astype(float)

    def cast(self, rays: np.ndarray) -> np.ndarray:
        """``first_hit_m`` of rays already laid out as Open3D takes them: (n, 6) float32,
        origin then unit direction; float32 distances. For callers that cast millions."""
        return self.scene.cast_rays(o3d.core.Tensor.from_numpy(rays))["t_hit"].numpy()

    def clear(self, a: np.ndarray, b: np.ndarray, margin_m: float = 1e-3) -> np.ndarray:
        """True where nothing lies between ``a[i]`` and ``b[i]`` (ends excluded by ``margin_m``)."""
        a = np.atleast_2d(np.asarray(a, float))
        b = np.broadcast_to(np.asarray(b, float), a.shape)
        d = b - a
        length = np.linalg.norm(d, axis=1)
        unit = d / np.maximum(length, 1e-12)[:, None]
        start = a + unit * margin_m
        hit = self.first_hit_m(start, unit)
        return hit >= length - 2 * margin_m
