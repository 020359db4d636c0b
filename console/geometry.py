"""Small geometry helpers for the scene: polylines as viser line segments, a ring mesh, 6D points to poses."""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def polyline_segments(points) -> np.ndarray:
    """Consecutive points (n, >=3) (m) as line segments (max(n-1, 0), 2, 3) for ``add_line_segments``."""
    try:
        p = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError):
        return np.zeros((0, 2, 3), dtype=np.float32)
    if p.ndim != 2 or p.shape[1] < 3 or len(p) < 2:
        return np.zeros((0, 2, 3), dtype=np.float32)
    p = p[:, :3]
    p = p[np.all(np.isfinite(p), axis=1)]
    if len(p) < 2:
        return np.zeros((0, 2, 3), dtype=np.float32)
    return np.stack([p[:-1], p[1:]], axis=1).astype(np.float32)


def ring_mesh(outer_radius: float, inner_radius: float, height: float, n: int = 48) -> tuple[np.ndarray, np.ndarray]:
    """A tube of ``outer_radius`` and ``inner_radius`` (m), ``height`` (m) along z, centred at the origin.

    Returns (vertices (4n, 3) float32, faces (8n, 3) uint32): outer wall, inner wall, top and bottom.
    """
    r_out, r_in, h = float(outer_radius), max(float(inner_radius), 0.0), float(height)
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    c, s = np.cos(a), np.sin(a)
    rings = [(r_out, h / 2), (r_out, -h / 2), (r_in, h / 2), (r_in, -h / 2)]  # 0 outer top, 1 outer bottom, 2 inner top, 3 inner bottom
    vertices = np.concatenate([np.stack([r * c, r * s, np.full(n, z)], axis=1) for r, z in rings]).astype(np.float32)
    i = np.arange(n)
    j = (i + 1) % n
    faces = []

    def quad(a0, a1, b0, b1):  # a0-a1 along one ring, b0-b1 along the other, counter-clockwise seen from outside
        faces.append(np.stack([a0, b0, a1], axis=1))
        faces.append(np.stack([a1, b0, b1], axis=1))

    OT, OB, IT, IB = 0, n, 2 * n, 3 * n
    quad(OB + i, OB + j, OT + i, OT + j)   # outer wall
    quad(IT + i, IT + j, IB + i, IB + j)   # inner wall (facing the axis)
    quad(OT + i, OT + j, IT + i, IT + j)   # top
    quad(IB + i, IB + j, OB + i, OB + j)   # bottom
    return vertices, np.concatenate(faces).astype(np.uint32)


def pose_of_point6(point6, reference_rotation) -> tuple[np.ndarray, np.ndarray] | None:
    """(position (3,) m, wxyz quaternion) of a 6D point ``[x, y, z, rx, ry, rz]`` (m, rad): ``R = exp(r) @ R_ref``.

    None for a missing or non-finite point.
    """
    if point6 is None:
        return None
    x = np.asarray(point6, dtype=np.float64)
    if x.shape != (6,) or not np.all(np.isfinite(x)):
        return None
    R = pin.exp3(x[3:]) @ np.asarray(reference_rotation)
    qx, qy, qz, qw = pin.Quaternion(R).coeffs()
    return x[:3].copy(), np.array([qw, qx, qy, qz])


def icosphere_mesh(radius: float, subdivisions: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """A sphere of ``radius`` (m) centred at the origin: (vertices (n, 3) float32, faces (m, 3) uint32)."""
    t = (1.0 + 5.0 ** 0.5) / 2.0
    v = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
                  [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], dtype=np.float64)
    f = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6],
         [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10],
         [8, 6, 7], [9, 8, 1]]
    vertices = [p / np.linalg.norm(p) for p in v]
    for _ in range(subdivisions):
        cache: dict[tuple[int, int], int] = {}

        def mid(a: int, b: int) -> int:
            key = (min(a, b), max(a, b))
            if key not in cache:
                m = vertices[a] + vertices[b]
                vertices.append(m / np.linalg.norm(m))
                cache[key] = len(vertices) - 1
            return cache[key]

        f = [tri for a, b, c in f for tri in ([a, mid(a, b), mid(c, a)], [b, mid(b, c), mid(a, b)],
                                               [c, mid(c, a), mid(b, c)], [mid(a, b), mid(b, c), mid(c, a)])]
    return (np.array(vertices) * float(radius)).astype(np.float32), np.array(f, dtype=np.uint32)
