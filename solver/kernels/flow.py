"""The particle flow of paper section 4.1-4.2: one sweep start -> goal, then one goal -> start."""

from __future__ import annotations

import numpy as np
from numba import njit

from solver.kernels.fast_math import FAST_MATH as _FAST

from solver.kernels.idealized import nearest_row_on_idealized

# Below this many particles an insertion sort ranks faster than argsort (no allocation).
_INSERTION_SORT_MAX = 64


@njit(cache=True, fastmath=_FAST)
def ranks(mu, u, d2, order, phi):
    """phi[i] = 1 for the particle closest to ``u``, 2 for the next, ... (the paper's rank index).

    ``d2`` (n,) float and ``order`` (n,) int are work arrays. Ties keep index order.
    """
    n = mu.shape[0]
    for i in range(n):
        acc = 0.0
        for j in range(mu.shape[1]):
            d = mu[i, j] - u[j]
            acc += d * d
        d2[i] = acc
    if n <= _INSERTION_SORT_MAX:
        for i in range(n):
            order[i] = i
        for i in range(1, n):
            key = order[i]
            kd = d2[key]
            j = i - 1
            while j >= 0 and d2[order[j]] > kd:
                order[j + 1] = order[j]
                j -= 1
            order[j + 1] = key
    else:
        order[:] = np.argsort(d2, kind="mergesort")
    for r in range(n):
        phi[order[r]] = r + 1.0


@njit(cache=True, fastmath=_FAST)
def sweep(mu, sigma, u, weights, a, v_max, closed, backward, kind, verts, cum, d2, order, phi, g3, v):
    """One Gauss-Seidel sweep over the particles (a particle sees its neighbours' new positions).

    Returns the largest single move (scaled m) of the sweep; no move exceeds ``v_max``.
    """
    n = mu.shape[0]
    dim = mu.shape[1]
    ranks(mu, u, d2, order, phi)  # decision 5: ranks from the positions at the start of the sweep
    w1 = weights[0]
    w2 = weights[1]
    w3 = weights[2]
    w4 = weights[3]
    vmax2 = v_max * v_max
    largest = 0.0
    for step in range(n):
        i = n - 1 - step if backward else step
        if not closed and (i == 0 or i == n - 1):
            continue  # decision 4: an open curve pins its start and its goal
        prev = i - 1 if i > 0 else n - 1
        nxt = i + 1 if i < n - 1 else 0
        falloff = 1.0 / (1.0 + a * phi[i] * phi[i])
        nearest_row_on_idealized(kind, verts, cum, mu, i, g3)
        v2 = 0.0
        for j in range(dim):
            m = mu[i, j]
            g = w1 * (m + falloff * (u[j] - m)) + w2 * sigma[i, j] + w3 * g3[j] + w4 * 0.5 * (mu[prev, j] + mu[nxt, j])
            v[j] = g - m
            v2 += v[j] * v[j]
        scale = 1.0
        if v2 > vmax2:
            scale = v_max / np.sqrt(v2)
            v2 = vmax2
        for j in range(dim):
            mu[i, j] += v[j] * scale
        if v2 > largest:
            largest = v2
    return np.sqrt(largest)
