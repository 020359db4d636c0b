"""One whole SDC update in one compiled call: validate, scale, two sweeps, refit, project.

Crossing from Python into a compiled function costs about 0.2 us per argument, so the SDC's state
lives in one float buffer and one int buffer (``SdcBuffers``) and the update takes three arguments.
The named numpy views in ``SdcBuffers`` share that memory, so Python reads the same state.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from solver.kernels.flow import sweep
from solver.kernels.idealized import KIND_CIRCLE, KIND_POLYLINE
from solver.kernels.spline import eval_piece, fit_spline, limit_travel, project_on_spline

INVALID_INPUT = -1.0

# Integer header slots.
_N, _CLOSED, _KIND, _M, _WINDOW, _ONCE, _NCUM, _GUARD = 0, 1, 2, 3, 4, 5, 6, 7
_OFF = 8  # offsets of the float blocks start here
_BLOCKS = ("mu", "sigma", "second", "knots", "verts", "cum", "scale", "params", "out", "param", "work", "goal_dir")
_HEADER = _OFF + len(_BLOCKS)


class SdcBuffers:
    """The SDC's state in two flat buffers, with named views.

    params = (w1, w2, w3, w4, a, v_max, max_projection_step); ``param`` holds the last projection parameter.
    """

    def __init__(self, mu0, kind: int, verts, cum, scale, closed: bool, window: int, goal_direction=None) -> None:
        n = mu0.shape[0]
        sizes = {
            "mu": n * 6,
            "sigma": n * 6,
            "second": n * 6,
            "knots": n + 1,
            "verts": verts.size,
            "cum": cum.size,
            "scale": 6,
            "params": 7,
            "out": 6,
            "param": 1,
            "work": 2 * n + 6 * 4,
            "goal_dir": 6,
        }
        self.ibuf = np.zeros(_HEADER + n, dtype=np.int64)
        offsets = {}
        total = 0
        for i, name in enumerate(_BLOCKS):
            offsets[name] = total
            self.ibuf[_OFF + i] = total
            total += sizes[name]
        self.buf = np.zeros(total)
        self.ibuf[_N] = n
        self.ibuf[_CLOSED] = int(closed)
        self.ibuf[_KIND] = kind
        self.ibuf[_M] = verts.shape[0]
        self.ibuf[_WINDOW] = window
        self.ibuf[_NCUM] = cum.size
        self.ibuf[_GUARD] = int(goal_direction is not None and not closed)

        def view(name, shape):
            o = offsets[name]
            return self.buf[o : o + sizes[name]].reshape(shape)

        self.mu = view("mu", (n, 6))
        self.sigma = view("sigma", (n, 6))
        self.second = view("second", (n, 6))
        self.knots = view("knots", (n + 1,))[: (n + 1 if closed else n)]
        self.verts = view("verts", verts.shape)
        self.cum = view("cum", (cum.size,))
        self.scale = view("scale", (6,))
        self.params = view("params", (7,))
        self.out = view("out", (6,))
        self.param = view("param", (1,))
        self.goal_dir = view("goal_dir", (6,))
        if goal_direction is not None:
            self.goal_dir[:] = goal_direction
        self.mu[:] = mu0
        self.sigma[:] = mu0
        self.verts[:] = verts
        self.cum[:] = cum
        self.scale[:] = scale

    @property
    def projected_once(self) -> bool:
        return bool(self.ibuf[_ONCE])


@njit(cache=True)
def sdc_step(buf, ibuf, u_raw):
    """Advance the particles toward the unscaled hand ``u_raw`` and write its unscaled projection to ``out``.

    Returns the new projection parameter, or ``INVALID_INPUT`` (nothing changed) for a NaN or inf in
    ``u_raw``.
    """
    # Literal True/False here lets numba compile one specialised body per curve kind (about 2x faster).
    if ibuf[_CLOSED] != 0:
        return _advance(buf, ibuf, u_raw, True)
    return _advance(buf, ibuf, u_raw, False)


@njit(cache=True)
def _advance(buf, ibuf, u_raw, closed):
    n = ibuf[_N]
    o = ibuf[_OFF : _OFF + 12]
    mu = buf[o[0] : o[0] + 6 * n].reshape((n, 6))
    sigma = buf[o[1] : o[1] + 6 * n].reshape((n, 6))
    second = buf[o[2] : o[2] + 6 * n].reshape((n, 6))
    knots = buf[o[3] : o[3] + (n + 1 if closed else n)]
    m = ibuf[_M]
    verts = buf[o[4] : o[4] + 6 * m].reshape((m, 6))
    cum = buf[o[5] : o[5] + ibuf[_NCUM]]
    scale = buf[o[6] : o[6] + 6]
    params = buf[o[7] : o[7] + 7]
    out = buf[o[8] : o[8] + 6]
    work = buf[o[10] : o[10] + 2 * n + 24]
    d2 = work[0:n]
    phi = work[n : 2 * n]
    g3 = work[2 * n : 2 * n + 6]
    v = work[2 * n + 6 : 2 * n + 12]
    us = work[2 * n + 12 : 2 * n + 18]
    order = ibuf[_HEADER : _HEADER + n]
    for j in range(6):
        if not np.isfinite(u_raw[j]):
            return INVALID_INPUT
        us[j] = u_raw[j] * scale[j]
    weights = params[0:4]
    a = params[4]
    v_max = params[5]
    if ibuf[_KIND] == KIND_CIRCLE:
        sweep(mu, sigma, us, weights, a, v_max, closed, False, KIND_CIRCLE, verts, cum, d2, order, phi, g3, v)
        sweep(mu, sigma, us, weights, a, v_max, closed, True, KIND_CIRCLE, verts, cum, d2, order, phi, g3, v)
    else:
        sweep(mu, sigma, us, weights, a, v_max, closed, False, KIND_POLYLINE, verts, cum, d2, order, phi, g3, v)
        sweep(mu, sigma, us, weights, a, v_max, closed, True, KIND_POLYLINE, verts, cum, d2, order, phi, g3, v)
    fit_spline(mu, closed, knots, second)
    first = ibuf[_ONCE] == 0
    # A closed curve's first projection searches all of it; an open curve starts at its start (the
    # robot's pose when the segment began), so a new segment never jumps.
    window = -1 if (first and closed) else ibuf[_WINDOW]
    sigma_prev = buf[o[9]]
    param = project_on_spline(mu, knots, second, closed, us, sigma_prev, window, out)
    if not (first and closed):
        limited = limit_travel(knots, closed, sigma_prev, param, params[6])
        if limited != param:
            param = limited
            pieces = n if closed else n - 1
            k = min(int(np.floor(param)), pieces - 1)
            eval_piece(mu, knots, second, closed, k, param - k, out)
    if ibuf[_GUARD] != 0:
        # The command never passes the goal plane (section 3.2: no skating past the goal). The
        # projection onto a half-space moves no point farther than it was, so it adds no jump.
        gd = buf[o[11] : o[11] + 6]
        past = 0.0
        for j in range(6):
            past += (out[j] - mu[n - 1, j]) * gd[j]
        if past > 0.0:
            for j in range(6):
                out[j] -= past * gd[j]
    ibuf[_ONCE] = 1
    buf[o[9]] = param
    for j in range(6):
        out[j] /= scale[j]
    return param
