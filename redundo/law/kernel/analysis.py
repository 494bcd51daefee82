"""The law's analysis at one configuration (compiled twin of :mod:`redundo.law.analysis`):
conditioning, damping, the Cholesky of M, the null-space direction, the range gradient
and the gain. Small dense linear algebra in loops (m <= a few dozen rows)."""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["prepare", "cholesky", "forward", "backward"]


@njit(cache=True)
def cholesky(M, shift, L):  # type: ignore[no-untyped-def]
    """L L^T = M - shift I for a small symmetric M; False if that is not positive definite."""
    n = M.shape[0]
    for i in range(n):
        for j in range(i + 1):
            acc = M[i, j] - (shift if i == j else 0.0)
            for k in range(j):
                acc -= L[i, k] * L[j, k]
            if i == j:
                if not acc > 0.0:
                    return False
                L[i, i] = np.sqrt(acc)
            else:
                L[i, j] = acc / L[j, j]
        for j in range(i + 1, n):
            L[i, j] = 0.0
    return True


@njit(cache=True)
def forward(L, b, out):  # type: ignore[no-untyped-def]
    """out = L^-1 b."""
    n = L.shape[0]
    for i in range(n):
        acc = b[i]
        for k in range(i):
            acc -= L[i, k] * out[k]
        out[i] = acc / L[i, i]


@njit(cache=True)
def backward(L, b, out):  # type: ignore[no-untyped-def]
    """out = L^-T b."""
    n = L.shape[0]
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for k in range(i + 1, n):
            acc -= L[k, i] * out[k]
        out[i] = acc / L[i, i]


@njit(cache=True)
def _smallest_singular_value(JJ):  # type: ignore[no-untyped-def]
    """sqrt of the smallest eigenvalue of J J^T (LAPACK; only for an ill-conditioned J)."""
    for i in range(JJ.shape[0]):
        for j in range(JJ.shape[1]):
            if not np.isfinite(JJ[i, j]):
                return 0.0
    smallest = np.linalg.eigvalsh(JJ)[0]
    return np.sqrt(smallest) if smallest > 0.0 else 0.0


@njit(cache=True)
def prepare(model, slot, nrows):  # type: ignore[no-untyped-def]
    """What the analysis and the gain need before the target is known: slot.JW = J W^-1,
    slot.L with L L^T = M = J W^-1 J^T + mu^2 I, slot.null_direction = -P g,
    slot.range_gradient = (J_W+ J)^T g. Returns (ok, sigma, mu^2, zeta, |P g|): ok False if
    M is not positive definite (a non-finite J); sigma = -1 when J's smallest singular value
    is above the threshold (not computed)."""
    J, JW, L, winv, gradient = slot.task_jac, slot.JW, slot.L, model.winv, slot.gradient
    m, nv = J.shape
    JJ = np.empty((m, m))
    M = np.empty((m, m))
    for i in range(m):
        for j in range(nv):
            JW[i, j] = J[i, j] * winv[j]
    for i in range(m):
        for k in range(i + 1):
            acc = 0.0
            accw = 0.0
            for j in range(nv):
                acc += J[i, j] * J[k, j]
                accw += JW[i, j] * J[k, j]
            JJ[i, k] = JJ[k, i] = acc
            M[i, k] = M[k, i] = accw
    threshold = model.sigma_threshold
    sigma = -1.0
    damping = 0.0
    if m > 0 and not cholesky(JJ, threshold * threshold, L):
        sigma = _smallest_singular_value(JJ)
        if sigma < threshold:
            damping = model.damping_max * model.damping_max * (1.0 - (sigma / threshold) ** 2)
    if not cholesky(M, -damping, L):
        return False, sigma, damping, 0.0, 0.0
    wg = winv * gradient
    t = np.empty(m)
    a1 = np.empty(m)
    Jwg = np.empty(m)
    for i in range(m):
        acc = 0.0
        for j in range(nv):
            acc += J[i, j] * wg[j]
        Jwg[i] = acc
    forward(L, Jwg, t)
    backward(L, t, a1)
    null_direction, range_gradient = slot.null_direction, slot.range_gradient
    for j in range(nv):
        acc1 = 0.0
        acc2 = 0.0
        for i in range(m):
            acc1 += JW[i, j] * a1[i]
            acc2 += J[i, j] * a1[i]
        null_direction[j] = acc1 - wg[j]
        range_gradient[j] = acc2
    # the gain: gain_safety / trace(P H_GN), P = W^-1 - W^-1 J^T M^-1 J W^-1, so that
    # trace(P H_GN) = sum_k c_k (ds_k^T W^-1 ds_k - |X ds_k|^2) with X = L^-1 J W^-1. Many
    # rows have one non-zero entry (joint sectors): |X ds_k|^2 is then a column norm of X.
    X, norms = slot.X, np.zeros(nv)
    for i in range(m):  # X = L^-1 J W^-1 by rows, every column at once
        for j in range(nv):
            X[i, j] = JW[i, j]
        for k in range(i):
            c = L[i, k]
            for j in range(nv):
                X[i, j] -= c * X[k, j]
        d = L[i, i]
        for j in range(nv):
            X[i, j] /= d
            norms[j] += X[i, j] * X[i, j]
    bound = 0.0
    ds, curvature = slot.ds, slot.curvature
    nonzero = np.empty(nv, dtype=np.int64)
    products = np.empty(m)
    for k in range(nrows):
        c = curvature[k]
        if c == 0.0:
            continue
        count = 0
        quad = 0.0
        for j in range(nv):
            d = ds[k, j]
            if d != 0.0:
                nonzero[count] = j
                count += 1
                quad += winv[j] * d * d
        if count == 1:
            j = nonzero[0]
            quad -= norms[j] * ds[k, j] * ds[k, j]
        else:  # each X_i . ds_k over the row's entries in order, every i at once
            for i in range(m):
                products[i] = 0.0
            for n in range(count):
                j = nonzero[n]
                d = ds[k, j]
                for i in range(m):
                    products[i] += X[i, j] * d
            for i in range(m):
                quad -= products[i] * products[i]
        bound += c * quad
    zeta = model.zeta_max
    if bound > 0.0:
        zeta = min(zeta, model.gain_safety / bound)
    largest = 0.0
    norm2 = 0.0
    for j in range(nv):
        largest = max(largest, abs(null_direction[j]))
        norm2 += null_direction[j] * null_direction[j]
    if largest * zeta > model.max_null_step:
        zeta = model.max_null_step / largest
    return True, sigma, damping, zeta, np.sqrt(norm2)
