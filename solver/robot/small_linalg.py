"""Dense linear algebra for the IK's tiny matrices (6x7 and so on), as plain numba loops.

At these sizes a BLAS/LAPACK call costs more than the arithmetic, and numba's ``np.linalg``
bindings take seconds to compile; these loops compile in a fraction of that and run faster.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def mat_mul_t(A, B):
    """A @ B.T for A (r, k), B (c, k)."""
    r, k = A.shape
    c = B.shape[0]
    out = np.zeros((r, c))
    for i in range(r):
        for j in range(c):
            acc = 0.0
            for t in range(k):
                acc += A[i, t] * B[j, t]
            out[i, j] = acc
    return out


@njit(cache=True)
def mat_t_mul(A, B):
    """A.T @ B for A (k, r), B (k, c)."""
    k, r = A.shape
    c = B.shape[1]
    out = np.zeros((r, c))
    for t in range(k):
        for i in range(r):
            a = A[t, i]
            if a == 0.0:
                continue
            for j in range(c):
                out[i, j] += a * B[t, j]
    return out


@njit(cache=True)
def mat_vec(A, x):
    """A @ x."""
    r, k = A.shape
    out = np.zeros(r)
    for i in range(r):
        acc = 0.0
        for t in range(k):
            acc += A[i, t] * x[t]
        out[i] = acc
    return out


@njit(cache=True)
def mat_t_vec(A, x):
    """A.T @ x."""
    k, r = A.shape
    out = np.zeros(r)
    for t in range(k):
        xt = x[t]
        for i in range(r):
            out[i] += A[t, i] * xt
    return out


@njit(cache=True)
def cholesky(G):
    """Lower factor L of the symmetric matrix G = L L^T, and False if G is not positive definite."""
    n = G.shape[0]
    L = np.zeros((n, n))
    for j in range(n):
        acc = G[j, j]
        for t in range(j):
            acc -= L[j, t] * L[j, t]
        if not acc > 0.0:
            return L, False
        d = np.sqrt(acc)
        L[j, j] = d
        for i in range(j + 1, n):
            acc = G[i, j]
            for t in range(j):
                acc -= L[i, t] * L[j, t]
            L[i, j] = acc / d
    return L, True


@njit(cache=True)
def cholesky_solve(L, B):
    """X with L L^T X = B, for B (n, c)."""
    n, c = B.shape
    X = B.copy()
    for col in range(c):
        for i in range(n):  # forward: L y = b
            acc = X[i, col]
            for t in range(i):
                acc -= L[i, t] * X[t, col]
            X[i, col] = acc / L[i, i]
        for i in range(n - 1, -1, -1):  # backward: L^T x = y
            acc = X[i, col]
            for t in range(i + 1, n):
                acc -= L[t, i] * X[t, col]
            X[i, col] = acc / L[i, i]
    return X


@njit(cache=True)
def lu_solve(K, rhs):
    """x with K x = rhs by Gaussian elimination with partial pivoting; (x, False) if K is singular."""
    n = K.shape[0]
    M = K.copy()
    x = rhs.copy()
    scale = 0.0
    for i in range(n):
        for j in range(n):
            scale = max(scale, abs(M[i, j]))
    tiny = 1e-14 * max(scale, 1e-300)
    for col in range(n):
        piv = col
        best = abs(M[col, col])
        for r in range(col + 1, n):
            if abs(M[r, col]) > best:
                best = abs(M[r, col])
                piv = r
        if best <= tiny:
            return x, False
        if piv != col:
            for j in range(n):
                tmp = M[col, j]
                M[col, j] = M[piv, j]
                M[piv, j] = tmp
            tmp = x[col]
            x[col] = x[piv]
            x[piv] = tmp
        inv = 1.0 / M[col, col]
        for r in range(col + 1, n):
            f = M[r, col] * inv
            if f == 0.0:
                continue
            for j in range(col, n):
                M[r, j] -= f * M[col, j]
            x[r] -= f * x[col]
    for i in range(n - 1, -1, -1):
        acc = x[i]
        for j in range(i + 1, n):
            acc -= M[i, j] * x[j]
        x[i] = acc / M[i, i]
    return x, True
