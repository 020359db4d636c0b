"""The C2 curve through the particles: a chord-length cubic spline, natural (open) or periodic (closed).

The spline parameter used outside is the *particle parameter* ``sigma``: ``k + t`` lies on the piece
between particle ``k`` and ``k + 1`` at local fraction ``t`` in [0, 1]. It follows the particles as
they move, so a hand projection searched near its previous ``sigma`` stays continuous in time.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from solver.kernels.fast_math import FAST_MATH as _FAST

# Knot spacing floor (scaled m): particles that gather on the hand keep a well-posed system.
MIN_KNOT_GAP = 1e-6


@njit(cache=True, fastmath=_FAST)
def _knots(points, closed, knots):
    n = points.shape[0]
    pieces = n if closed else n - 1
    knots[0] = 0.0
    for k in range(pieces):
        b = (k + 1) % n
        d2 = 0.0
        for j in range(points.shape[1]):
            d = points[b, j] - points[k, j]
            d2 += d * d
        knots[k + 1] = knots[k] + max(np.sqrt(d2), MIN_KNOT_GAP)


@njit(cache=True, fastmath=_FAST)
def fit_spline(points, closed, knots, second):
    """Fill ``knots`` ((n,) open, (n+1,) closed) and the second derivatives ``second`` ((n, 6)).

    Natural end conditions for an open curve; periodic for a closed one (cyclic tridiagonal system
    solved by Sherman-Morrison). O(n) time, no allocation beyond three (n,) work arrays.
    """
    n = points.shape[0]
    dim = points.shape[1]
    _knots(points, closed, knots)
    sub = np.empty(n)
    diag = np.empty(n)
    sup = np.empty(n)
    if not closed:
        for j in range(dim):
            second[0, j] = 0.0
            second[n - 1, j] = 0.0
        m = n - 2
        if m <= 0:
            return
        # Thomas algorithm on the interior rows, all six columns at once.
        for i in range(1, n - 1):
            h0 = knots[i] - knots[i - 1]
            h1 = knots[i + 1] - knots[i]
            sub[i] = h0
            diag[i] = 2.0 * (h0 + h1)
            sup[i] = h1
            for j in range(dim):
                second[i, j] = 6.0 * ((points[i + 1, j] - points[i, j]) / h1 - (points[i, j] - points[i - 1, j]) / h0)
        for i in range(2, n - 1):
            w = sub[i] / diag[i - 1]
            diag[i] -= w * sup[i - 1]
            for j in range(dim):
                second[i, j] -= w * second[i - 1, j]
        for j in range(dim):
            second[n - 2, j] /= diag[n - 2]
        for i in range(n - 3, 0, -1):
            for j in range(dim):
                second[i, j] = (second[i, j] - sup[i] * second[i + 1, j]) / diag[i]
        return
    # Periodic: row i couples M[i-1], M[i], M[i+1] (indices mod n).
    for i in range(n):
        ip = (i + 1) % n
        im = (i - 1) % n
        h0 = knots[i] - knots[i - 1] if i > 0 else knots[n] - knots[n - 1]
        h1 = knots[i + 1] - knots[i]
        sub[i] = h0
        diag[i] = 2.0 * (h0 + h1)
        sup[i] = h1
        for j in range(dim):
            second[i, j] = 6.0 * ((points[ip, j] - points[i, j]) / h1 - (points[i, j] - points[im, j]) / h0)
    alpha = sup[n - 1]  # bottom-left corner
    beta = sub[0]  # top-right corner
    gamma = -diag[0]
    bb = diag.copy()
    bb[0] = diag[0] - gamma
    bb[n - 1] = diag[n - 1] - alpha * beta / gamma
    z = np.zeros(n)
    z[0] = gamma
    z[n - 1] = alpha
    # Forward sweep of the modified tridiagonal system for the right-hand sides and for z.
    cp = np.empty(n)
    cp[0] = sup[0] / bb[0]
    for j in range(dim):
        second[0, j] /= bb[0]
    z[0] /= bb[0]
    for i in range(1, n):
        den = bb[i] - sub[i] * cp[i - 1]
        cp[i] = sup[i] / den if i < n - 1 else 0.0
        for j in range(dim):
            second[i, j] = (second[i, j] - sub[i] * second[i - 1, j]) / den
        z[i] = (z[i] - sub[i] * z[i - 1]) / den
    for i in range(n - 2, -1, -1):
        for j in range(dim):
            second[i, j] -= cp[i] * second[i + 1, j]
        z[i] -= cp[i] * z[i + 1]
    zf = 1.0 + z[0] + beta * z[n - 1] / gamma
    for j in range(dim):
        fact = (second[0, j] + beta * second[n - 1, j] / gamma) / zf
        for i in range(n):
            second[i, j] -= fact * z[i]


@njit(cache=True, fastmath=_FAST)
def eval_piece(points, knots, second, closed, k, t, out):
    """Write the spline point on piece ``k`` at local fraction ``t`` into ``out``."""
    n = points.shape[0]
    b = (k + 1) % n if closed else k + 1
    h = knots[k + 1] - knots[k]
    a_ = 1.0 - t
    c1 = (a_ * a_ * a_ - a_) * h * h / 6.0
    c2 = (t * t * t - t) * h * h / 6.0
    for j in range(points.shape[1]):
        out[j] = a_ * points[k, j] + t * points[b, j] + c1 * second[k, j] + c2 * second[b, j]


@njit(cache=True, fastmath=_FAST)
def _piece_coefficients(points, knots, second, closed, k, coef):
    """Power-basis coefficients ``coef`` (4, 6): piece ``k`` is c0 + c1 t + c2 t^2 + c3 t^3, t in [0, 1]."""
    n = points.shape[0]
    b = (k + 1) % n if closed else k + 1
    h = knots[k + 1] - knots[k]
    q = h * h / 6.0
    for j in range(points.shape[1]):
        mk = second[k, j]
        mb = second[b, j]
        coef[0, j] = points[k, j]
        coef[1, j] = points[b, j] - points[k, j] - q * (2.0 * mk + mb)
        coef[2, j] = 3.0 * q * mk
        coef[3, j] = q * (mb - mk)


@njit(cache=True, fastmath=_FAST)
def _dist2_poly(coef, u, t):
    d2 = 0.0
    for j in range(u.shape[0]):
        d = coef[0, j] + t * (coef[1, j] + t * (coef[2, j] + t * coef[3, j])) - u[j]
        d2 += d * d
    return d2


@njit(cache=True, fastmath=_FAST)
def _nearest_on_piece(coef, u):
    """(t, squared distance) of the point of the cubic piece ``coef`` nearest ``u``.

    Five samples pick the basin, then Newton steps on d/dt |p(t) - u|^2 = 0, clamped to [0, 1]; a step
    that does not bring the point closer is refused, so the result is never worse than the samples.
    """
    best_t = 0.0
    best_d2 = np.inf
    for i in range(5):
        t = 0.25 * i
        d2 = _dist2_poly(coef, u, t)
        if d2 < best_d2:
            best_d2 = d2
            best_t = t
    t = best_t
    for _ in range(6):
        f = 0.0
        fp = 0.0
        for j in range(u.shape[0]):
            c1 = coef[1, j]
            c2 = coef[2, j]
            c3 = coef[3, j]
            d = coef[0, j] + t * (c1 + t * (c2 + t * c3)) - u[j]
            dp = c1 + t * (2.0 * c2 + 3.0 * t * c3)
            dpp = 2.0 * c2 + 6.0 * t * c3
            f += d * dp
            fp += dp * dp + d * dpp
        if fp <= 1e-300:
            break
        t_new = min(1.0, max(0.0, t - f / fp))
        d2 = _dist2_poly(coef, u, t_new)
        if d2 >= best_d2:
            break
        best_d2 = d2
        best_t = t_new
        if abs(t_new - t) < 1e-12:
            break
        t = t_new
    return best_t, best_d2


@njit(cache=True, fastmath=_FAST)
def project_on_spline(points, knots, second, closed, u, sigma_prev, window, out):
    """Project ``u`` onto the spline, searching the pieces within ``window`` of ``sigma_prev``.

    ``window < 0`` searches every piece (the first projection). Returns the new ``sigma`` and writes
    the projected point into ``out``. A closed curve's window wraps; an open one's is clipped, so
    ``sigma`` stays in [0, n - 1] and never passes the last (goal) particle.
    """
    n = points.shape[0]
    pieces = n if closed else n - 1
    coef = np.empty((4, points.shape[1]))
    if window < 0 or 2 * window + 1 >= pieces:
        first = 0
        count = pieces
    else:
        k0 = int(np.floor(sigma_prev))
        if not closed:
            k0 = min(max(k0, 0), pieces - 1)
        first = k0 - window
        count = 2 * window + 1
        if not closed:
            if first < 0:
                first = 0
            if first + count > pieces:
                count = pieces - first
    best_d2 = np.inf
    best_k = 0
    best_t = 0.0
    for i in range(count):
        k = (first + i) % pieces
        _piece_coefficients(points, knots, second, closed, k, coef)
        t, d2 = _nearest_on_piece(coef, u)
        if d2 < best_d2:
            best_d2 = d2
            best_k = k
            best_t = t
    eval_piece(points, knots, second, closed, best_k, best_t, out)
    return best_k + best_t


@njit(cache=True, fastmath=_FAST)
def limit_travel(knots, closed, sigma_prev, sigma_new, max_step):
    """``sigma_new`` moved back toward ``sigma_prev`` so the arc length (chord-knot units, scaled m)
    between them is at most ``max_step``: the projection travels along the curve at a bounded speed,
    so a hand crossing the inside of a corner never makes the command jump across it."""
    pieces = knots.shape[0] - 1
    k0 = min(int(np.floor(sigma_prev)), pieces - 1)
    k1 = min(int(np.floor(sigma_new)), pieces - 1)
    s0 = knots[k0] + (sigma_prev - k0) * (knots[k0 + 1] - knots[k0])
    s1 = knots[k1] + (sigma_new - k1) * (knots[k1 + 1] - knots[k1])
    total = knots[pieces]
    delta = s1 - s0
    if closed:
        delta = (delta + 0.5 * total) % total - 0.5 * total
    if abs(delta) <= max_step:
        return sigma_new
    s = s0 + (max_step if delta > 0 else -max_step)
    if closed:
        s = s % total
    else:
        s = min(max(s, 0.0), total)
    k = int(np.searchsorted(knots, s, side="right")) - 1
    k = min(max(k, 0), pieces - 1)
    h = knots[k + 1] - knots[k]
    t = (s - knots[k]) / h if h > 0 else 0.0
    return k + min(max(t, 0.0), 1.0)


@njit(cache=True, fastmath=_FAST)
def sample_spline(points, knots, second, closed, per_piece, out):
    """Fill ``out`` with ``per_piece`` samples per piece (plus the end point of an open curve)."""
    n = points.shape[0]
    pieces = n if closed else n - 1
    buf = np.empty(points.shape[1])
    row = 0
    for k in range(pieces):
        for i in range(per_piece):
            eval_piece(points, knots, second, closed, k, i / per_piece, buf)
            out[row, :] = buf
            row += 1
    if not closed:
        out[row, :] = points[n - 1]
