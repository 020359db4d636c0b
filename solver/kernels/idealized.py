"""Nearest points on the idealized curves: a polyline and a circle in a position plane (scaled 6D)."""

from __future__ import annotations

import numpy as np
from numba import njit

from solver.kernels.fast_math import FAST_MATH as _FAST

KIND_POLYLINE = 0
KIND_CIRCLE = 1


@njit(cache=True, fastmath=_FAST)
def nearest_on_polyline(verts, cum, x, out):
    """Write the nearest point of the polyline ``verts`` (m, 6) to ``x`` into ``out``; return its arc length.

    ``cum`` (m,) is the arc length at each vertex. Ties go to the earlier segment.
    """
    return nearest_row_on_idealized(KIND_POLYLINE, verts, cum, x.reshape((1, x.shape[0])), 0, out)


@njit(cache=True, fastmath=_FAST)
def nearest_on_circle(center, e1, e2, radius, x, out):
    """Write the nearest point of the circle ``center + radius (cos a e1 + sin a e2)`` to ``x``; return a (rad).

    ``e1``, ``e2`` are orthonormal 6D directions. For a point on the axis every circle point is
    equally near: the angle 0 is returned.
    """
    c1 = 0.0
    c2 = 0.0
    for j in range(x.shape[0]):
        d = x[j] - center[j]
        c1 += d * e1[j]
        c2 += d * e2[j]
    angle = 0.0
    if c1 * c1 + c2 * c2 > 1e-30:
        angle = np.arctan2(c2, c1)
    ca = np.cos(angle)
    sa = np.sin(angle)
    for j in range(x.shape[0]):
        out[j] = center[j] + radius * (ca * e1[j] + sa * e2[j])
    return angle


@njit(cache=True, fastmath=_FAST)
def nearest_row_on_idealized(kind, verts, cum, points, row, out):
    """Nearest idealized-curve point to ``points[row]`` (no view of the row is made: hot loop).

    A polyline passes its vertices and arc lengths; a circle passes ``verts`` = [center, e1, e2] and
    ``cum[0]`` = its radius. Returns the arc length on a polyline (0.0 for a circle: unused there).
    """
    dim = points.shape[1]
    if kind == KIND_CIRCLE:
        # No trigonometry in the hot loop: the nearest circle point is the in-plane offset rescaled.
        c1 = 0.0
        c2 = 0.0
        for j in range(dim):
            d = points[row, j] - verts[0, j]
            c1 += d * verts[1, j]
            c2 += d * verts[2, j]
        norm = np.sqrt(c1 * c1 + c2 * c2)
        if norm > 1e-15:
            c1 /= norm
            c2 /= norm
        else:
            c1 = 1.0
            c2 = 0.0
        for j in range(dim):
            out[j] = verts[0, j] + cum[0] * (c1 * verts[1, j] + c2 * verts[2, j])
        return 0.0
    best_d2 = np.inf
    best_k = 0
    best_t = 0.0
    for k in range(verts.shape[0] - 1):
        seg2 = 0.0
        dot = 0.0
        for j in range(dim):
            dj = verts[k + 1, j] - verts[k, j]
            seg2 += dj * dj
            dot += (points[row, j] - verts[k, j]) * dj
        t = min(1.0, max(0.0, dot / seg2)) if seg2 > 0.0 else 0.0
        d2 = 0.0
        for j in range(dim):
            d = points[row, j] - verts[k, j] - t * (verts[k + 1, j] - verts[k, j])
            d2 += d * d
        if d2 < best_d2:
            best_d2 = d2
            best_k = k
            best_t = t
    for j in range(dim):
        out[j] = verts[best_k, j] + best_t * (verts[best_k + 1, j] - verts[best_k, j])
    return cum[best_k] + best_t * (cum[best_k + 1] - cum[best_k])
