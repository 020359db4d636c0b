"""A small dense convex QP, solved exactly by a primal active-set method (numba).

    minimise 0.5 x^T H x + c^T x   subject to   A x >= b

with H symmetric positive definite and a *feasible* start point (Nocedal & Wright, Numerical
Optimization, algorithm 16.3). Every iterate stays feasible, so stopping early (iteration cap)
still returns a point that satisfies every constraint: the IK relies on that for its hard bounds.
Sized for the IK's 7 variables and a few dozen rows; nothing here is specific to robots.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from solver.robot.small_linalg import lu_solve


@njit(cache=True)
def solve_qp_active_set(H, c, A, b, m, x, active, max_iter):
    """Minimise from the feasible ``x`` (updated in place) over the first ``m`` rows of ``A x >= b``.

    ``active`` (bool, >= m) receives the final working set. Returns the number of iterations, or
    ``-iterations`` when the cap was hit (x is then feasible but maybe not optimal).
    """
    n = x.shape[0]
    for i in range(m):
        active[i] = False
    idx = np.empty(max(m, 1), dtype=np.int64)
    have_multipliers = False
    lam = np.zeros(max(m, 1))
    k = 0
    for it in range(max_iter):
        if not have_multipliers:
            k = 0
            for i in range(m):
                if active[i]:
                    idx[k] = i
                    k += 1
            size = n + k
            kkt = np.zeros((size, size))
            rhs = np.zeros(size)
            for r in range(n):
                acc = c[r]
                for s in range(n):
                    kkt[r, s] = H[r, s]
                    acc += H[r, s] * x[s]
                rhs[r] = -acc
            for j in range(k):
                row = idx[j]
                for s in range(n):
                    kkt[s, n + j] = -A[row, s]
                    kkt[n + j, s] = A[row, s]
            sol, ok = lu_solve(kkt, rhs)
            if not ok:  # a dependent working set (numerically): stop at the feasible x
                return -(it + 1)
            pnorm = 0.0
            xnorm = 0.0
            for s in range(n):
                pnorm = max(pnorm, abs(sol[s]))
                xnorm = max(xnorm, abs(x[s]))
            for j in range(k):
                lam[j] = sol[n + j]
            if pnorm > 1e-13 * (1.0 + xnorm):
                # step along p up to the first blocking constraint
                alpha = 1.0
                block = -1
                for i in range(m):
                    if active[i]:
                        continue
                    ap = 0.0
                    ax = 0.0
                    for s in range(n):
                        ap += A[i, s] * sol[s]
                        ax += A[i, s] * x[s]
                    if ap < -1e-14:
                        t = (ax - b[i]) / (-ap)
                        if t < 0.0:
                            t = 0.0
                        if t < alpha:
                            alpha = t
                            block = i
                for s in range(n):
                    x[s] += alpha * sol[s]
                if block >= 0:
                    active[block] = True
                    continue
                # a full step: x is the minimiser on the working set, the multipliers are unchanged
                have_multipliers = True
                continue
        have_multipliers = False
        # p = 0: optimal when every multiplier of the working set is >= 0
        worst = -1
        worst_val = -1e-12
        for j in range(k):
            if lam[j] < worst_val:
                worst_val = lam[j]
                worst = idx[j]
        if worst < 0:
            return it + 1
        active[worst] = False
    return -max_iter
