"""Every joint's static torque within its effort limit on one sole (compiled twin of
:mod:`redundo.objective.torque` and :func:`redundo.physics.single_support.torques_of`).

The controller runs the Pinocchio passes (:func:`redundo.physics.single_support.support_passes`)
into the slot when the target's support is one sole: gravity's generalized force g
(``slot.static_gravity``), B = -J_p^T on the sole's wrench components (``slot.contact_map``)
and A = dF/dq (``slot.static_derivative``), and sets ``slot.torque_on``. Here:
w = -B_b^-1 g_b, tau = (g + B w)_a, d tau / dq = A_a - B_a B_b^-1 A_b, and the interval rows of
-e_j <= tau_j <= e_j, all upper sides then all lower sides (as interval_rows stacks them).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .base import interval
from .records import TORQUE

__all__ = ["torque_rows"]


@njit(cache=True)
def torque_rows(model, slot, row):  # type: ignore[no-untyped-def]
    """2 rows per actuated joint when ``slot.torque_on[0]``, none otherwise."""
    if not slot.torque_on[0]:
        return row
    nb = model.base_nv
    g, B, A = slot.static_gravity, slot.contact_map, slot.static_derivative
    nv = g.shape[0]
    # [w | X] = B_b^-1 [-g_b | A_b], by Gaussian elimination with partial pivoting on the
    # small square B_b (np.linalg.solve here cost seconds of the first compile)
    Bb = np.empty((nb, nb))
    R = np.empty((nb, 1 + nv))
    for i in range(nb):
        for c in range(nb):
            Bb[i, c] = B[i, c]
        R[i, 0] = -g[i]
        for j in range(nv):
            R[i, 1 + j] = A[i, j]
    _solve_square(Bb, R)
    w, X = R[:, 0], R[:, 1:]
    effort = model.torque_effort
    n = effort.shape[0]
    dtau = np.empty(nv)
    for k in range(n):
        i = nb + k
        tau = g[i]
        for c in range(B.shape[1]):
            tau += B[i, c] * w[c]
        for j in range(nv):
            acc = A[i, j]
            for c in range(B.shape[1]):
                acc -= B[i, c] * X[c, j]
            dtau[j] = acc
        interval(model, slot, TORQUE, tau, dtau, -effort[k], effort[k], row + k, n)
    return row + 2 * n


@njit(cache=True)
def _solve_square(M, R):  # type: ignore[no-untyped-def]
    """R = M^-1 R in place (M overwritten by its elimination), partial pivoting; M square and
    invertible (B_b of a sole's wrench components: a singular one gives inf or NaN, as NumPy's
    solve would raise, and the rows are then not finite)."""
    n, k = M.shape[0], R.shape[1]
    for col in range(n):
        pivot = col
        for i in range(col + 1, n):
            if abs(M[i, col]) > abs(M[pivot, col]):
                pivot = i
        if pivot != col:
            for c in range(n):
                M[col, c], M[pivot, c] = M[pivot, c], M[col, c]
            for c in range(k):
                R[col, c], R[pivot, c] = R[pivot, c], R[col, c]
        d = M[col, col]
        for i in range(col + 1, n):
            f = M[i, col] / d if d != 0.0 else np.inf
            for c in range(col, n):
                M[i, c] -= f * M[col, c]
            for c in range(k):
                R[i, c] -= f * R[col, c]
    for col in range(n - 1, -1, -1):
        d = M[col, col]
        for c in range(k):
            acc = R[col, c]
            for j in range(col + 1, n):
                acc -= M[col, j] * R[j, c]
            R[col, c] = acc / d if d != 0.0 else acc * np.inf
