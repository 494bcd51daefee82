"""The planner's passes on the compiled engine (compiled twins of
:meth:`redundo.planner.problem.PlanProblem.rollout` and the adjoints of
:mod:`redundo.planner.adjoint`).

One call runs a whole forward pass: every sample's sub-steps with the law's own analysis
(:func:`.analysis.prepare` for the conditioning, the damping and chol(M);
:func:`.step.direction` for e and the task step A e), the feet task, V and grad V at each
end-of-sample configuration with the law's own constraint rows and penalty
(:func:`.step.rows`, :func:`.penalty.penalty`), on kinematics computed here
(:mod:`.kinematics`). A second call runs the exact backward pass on what the forward pass
stored, through dJ/dq (:mod:`.hessian`), dIntegrate and dDifference (:mod:`.lie`); a third
the paper's eq. 6. The record :class:`~.plan_records.Plan` says which samples (its window),
from which sample the cost counts (a free start: the first step only chooses where the
plan starts), and the terminal term:

.. math::

    T = \\lambda^T c + \\tfrac12 \\sum_i w_i c_i^2, \\qquad c = q_N \\ominus r,

r a fixed configuration (the periodic plan, as the receding horizon's terminal cost) or
the start shifted by the stride, q_s + s (the periodic boundary, with its multiplier).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .analysis import backward as solve_upper
from .analysis import forward as solve_lower
from .analysis import prepare
from .frames import frame_jacobians
from .hessian import hessian_products
from .kinematics import frame_placements, placements
from .lie import FAST, difference, difference_transpose, integrate, integrate_transpose
from .penalty import penalty
from .plan_records import NONE, PERIODIC
from .step import direction, read_tree, rows
from .task import feet_task

__all__ = ["forward", "backward", "paper_backward", "evaluate_configuration", "feet_kinematics"]


@njit(cache=True, fastmath=FAST, error_model="numpy")
def feet_kinematics(plan, q):  # type: ignore[no-untyped-def]
    """The feet task and its Jacobian at q (a correction's start needs no more)."""
    kin, slot = plan.kin, plan.slot
    model = slot.model
    n_feet = model.n_feet
    placements(kin, q)
    frame_placements(kin, n_feet, slot.H)
    frame_jacobians(kin.J, slot.H[:n_feet], model.frame_masks[:n_feet], slot.jac[:n_feet])
    feet_task(model, slot)


@njit(cache=True, fastmath=FAST, error_model="numpy")
def evaluate_configuration(plan, q, sample):  # type: ignore[no-untyped-def]
    """Everything the law evaluates at q for the CoM region of trajectory sample *sample*:
    the kinematics, every row, V, grad V and its terms (into the slot); returns V."""
    slot = plan.slot
    read_tree(plan.kin, slot, q)
    nrows = rows(slot, q, plan.halfspaces[sample, :plan.nhalf[sample]], False)
    return penalty(slot.model, slot, nrows)


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _store_sample(plan, n, total):  # type: ignore[no-untyped-def]
    slot = plan.slot
    plan.V[n] = total
    for j in range(slot.gradient.shape[0]):
        plan.grad[n, j] = slot.gradient[j]
    for k in range(plan.terms.shape[1]):
        plan.terms[n, k] = slot.terms[k]


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _singular_vectors(J, left, right):  # type: ignore[no-untyped-def]
    """sigma and its unit singular vectors, J^T left = sigma right (eigh of J J^T, as
    :func:`redundo.law.analysis.singular_vectors`)."""
    m, nv = J.shape
    JJ = np.empty((m, m))
    for i in range(m):
        for k in range(m):
            acc = 0.0
            for j in range(nv):
                acc += J[i, j] * J[k, j]
            JJ[i, k] = acc
    values, vectors = np.linalg.eigh(JJ)
    sigma = np.sqrt(max(values[0], 0.0))
    for i in range(m):
        left[i] = vectors[i, 0]
    for j in range(nv):
        acc = 0.0
        for i in range(m):
            acc += J[i, j] * left[i]
        right[j] = acc / sigma if sigma > 0.0 else 0.0
    return sigma


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _terminal(plan, n_last, counted):  # type: ignore[no-untyped-def]
    """T at q_N (see the module doc); its residual c into scratch[6]."""
    kind = plan.terminal_kind[0]
    if kind == NONE:
        return 0.0
    kin = plan.kin
    ref = plan.terminal_ref
    if kind == PERIODIC:
        for i in range(ref.shape[0]):
            ref[i] = plan.q[counted, i] + plan.shift[i]
    c = plan.scratch[6]
    difference(kin.kind, kin.iq, kin.iv, ref, plan.q[n_last], c, plan.work)
    value = 0.0
    for i in range(c.shape[0]):
        value += plan.terminal_multiplier[i] * c[i] + 0.5 * plan.terminal_weight[i] * c[i] * c[i]
    return value


@njit(cache=True, fastmath=FAST, error_model="numpy")
def forward(plan):  # type: ignore[no-untyped-def]
    """The forward pass over the window from plan.q[0] (see the module doc): every q_n, V_n,
    its gradient and the stage terms, and what each sub-step's adjoint needs. Returns the
    cost, or inf when a configuration left the region where the law is defined (M not
    positive definite, a value not finite)."""
    kin, slot = plan.kin, plan.slot
    model = slot.model
    first, horizon, counted = plan.window[0], plan.window[1], plan.window[2]
    nv = plan.weights.shape[0]
    m = plan.targets.shape[1]
    n_feet = model.n_feet
    steps = plan.corrections + 1
    weights, winv = plan.weights, model.winv
    Xu = plan.scratch_m[0]
    q = plan.q
    total = evaluate_configuration(plan, q[0], first)
    _store_sample(plan, 0, total)
    for n in range(horizon):
        target = plan.targets[first + n + 1]
        for j in range(steps):
            p = plan.sub_q[n, j]
            if j == 0:
                p[:] = q[n]
            for r in range(m):
                for c in range(nv):
                    plan.sub_J[n, j, r, c] = slot.task_jac[r, c]
            for f in range(n_feet):
                for r in range(6):
                    for c in range(nv):
                        plan.sub_jac[n, j, f, r, c] = slot.jac[f, r, c]
            ok, sigma, damping, _, _ = prepare(model, slot, 0)
            if not ok:
                return np.inf
            for r in range(m):
                for c in range(m):
                    plan.sub_L[n, j, r, c] = slot.L[r, c]
            plan.sub_damping[n, j, 0] = damping
            plan.sub_damping[n, j, 1] = 0.0
            if damping > 0.0:
                s = _singular_vectors(slot.task_jac, plan.sub_left[n, j], plan.sub_right[n, j])
                plan.sub_damping[n, j, 1] = -2.0 * model.damping_max ** 2 * s / model.sigma_threshold ** 2
            direction(slot, p, target, 0.0)
            v = plan.sub_v[n, j]
            for r in range(m):
                plan.sub_e[n, j, r] = model.e[r]
            for c in range(nv):
                v[c] = model.task_step[c]
            if j == 0:
                u = plan.controls[n]
                if plan.follow[n]:
                    difference(kin.kind, kin.iq, kin.iv, p, plan.reference[n + 1], u, plan.work)
                    for c in range(nv):
                        u[c] *= weights[c]
                # P u = W^-1 u - X^T X W^-1 ... with X = L^-1 J W^-1 (prepare's): P u = W^-1 u - X^T (X u)
                X = slot.X
                for r in range(m):
                    acc = 0.0
                    for c in range(nv):
                        acc += X[r, c] * u[c]
                    Xu[r] = acc
                for c in range(nv):
                    acc = 0.0
                    for r in range(m):
                        acc += X[r, c] * Xu[r]
                    v[c] += winv[c] * u[c] - acc
            nxt = plan.sub_q[n, j + 1] if j + 1 < steps else q[n + 1]
            integrate(kin.kind, kin.iq, kin.iv, p, v, nxt, plan.work)
            if j + 1 < steps:
                feet_kinematics(plan, nxt)
        value = evaluate_configuration(plan, q[n + 1], first + n + 1)
        _store_sample(plan, n + 1, value)
        d = plan.motion[n]
        difference(kin.kind, kin.iq, kin.iv, q[n], q[n + 1], d, plan.work)
        kinetic = 0.0
        excess2 = 0.0
        bounds = plan.bounds[first + n]
        rho = plan.velocity_weight
        for c in range(nv):
            kinetic += 0.5 * weights[c] * d[c] * d[c]
            grad = 0.0
            if rho > 0.0 and np.isfinite(bounds[c]):
                excess = abs(d[c]) / bounds[c] - 1.0
                if excess > 0.0:
                    excess2 += excess * excess
                    grad = rho * excess * (1.0 if d[c] > 0 else -1.0) / bounds[c]
            plan.velocity_grad[n, c] = grad
        plan.kinetic[n] = kinetic
        plan.velocity[n] = 0.5 * rho * excess2
    cost = 0.0
    for n in range(counted, horizon + 1):
        cost += plan.V[n]
        if n > counted:
            cost += plan.kinetic[n - 1] + plan.velocity[n - 1]
    terminal = _terminal(plan, horizon, counted)
    plan.terminal_value[0] = terminal
    cost += terminal
    if not np.isfinite(cost):
        return np.inf
    return cost


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _cholesky_solve(L, b, tmp, out):  # type: ignore[no-untyped-def]
    """out = (L L^T)^-1 b."""
    solve_lower(L, b, tmp)
    solve_upper(L, tmp, out)


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _stage_adjoints(plan, own, ahead):  # type: ignore[no-untyped-def]
    """own[n] = dl/dq_n and ahead[n] = dl_{n+1}/dq_n of the running and terminal terms."""
    kin = plan.kin
    horizon, counted = plan.window[1], plan.window[2]
    nv = plan.weights.shape[0]
    k_vec, d0, d1 = plan.scratch[3], plan.scratch[4], plan.scratch[5]
    for n in range(horizon + 1):
        for c in range(nv):
            own[n, c] = plan.grad[n, c] if n >= counted else 0.0
            ahead[n, c] = 0.0
    for n in range(counted + 1, horizon + 1):
        for c in range(nv):
            k_vec[c] = plan.weights[c] * plan.motion[n - 1, c] + plan.velocity_grad[n - 1, c]
        difference_transpose(kin.kind, kin.iq, kin.iv, plan.q[n - 1], plan.q[n], k_vec, d0, d1, plan.work,
                             plan.work6)
        for c in range(nv):
            own[n, c] += d1[c]
            ahead[n - 1, c] += d0[c]
    if plan.terminal_kind[0] != NONE:
        residual = plan.scratch[6]
        _terminal(plan, horizon, counted)
        for c in range(nv):
            k_vec[c] = plan.terminal_multiplier[c] + plan.terminal_weight[c] * residual[c]
        difference_transpose(kin.kind, kin.iq, kin.iv, plan.terminal_ref, plan.q[horizon], k_vec, d0, d1,
                             plan.work, plan.work6)
        for c in range(nv):
            own[horizon, c] += d1[c]
        if plan.terminal_kind[0] == PERIODIC:  # r = q_s + shift moves with q_s, d r = d q_s
            for c in range(nv):
                own[counted, c] += d0[c]
    return None


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _substep_adjoint(plan, n, j, lam, grad_u, with_state):  # type: ignore[no-untyped-def]
    """lam <- dC/dp from lam = dC/dp+ (sub-step j of step n); grad_u <- dC/du_n when j = 0
    (:meth:`redundo.planner.problem.SubStep.backward`): with nu = (dp+/dv)^T lam+,
    a = M^-1 J W^-1 nu, y = M^-1 (e - J W^-1 u) and b(alpha, beta)_i = alpha^T dJ/dp_i beta,

        dC/du = P nu = W^-1 (nu - J^T a),
        dC/dp = (dp+/dp)^T lam+ - J^T a + b(y, P nu) - b(a, W^-1 (J^T y + u))
                - (a . y) d'(sigma) b(s_left, s_right)."""
    kin, model = plan.kin, plan.slot.model
    winv = model.winv
    nv = winv.shape[0]
    J, L, e = plan.sub_J[n, j], plan.sub_L[n, j], plan.sub_e[n, j]
    m = e.shape[0]
    s = plan.scratch
    nu, dq, jta = s[0], s[1], s[3]
    sm = plan.scratch_m
    t1, tmp, a, y = sm[0], sm[1], sm[2], sm[3]
    alphas, betas, scales = plan.alphas, plan.betas, plan.scales
    p_nu, w2 = betas[0], betas[1]
    integrate_transpose(kin.kind, kin.iq, kin.iv, plan.sub_q[n, j], plan.sub_v[n, j], lam, dq, nu, plan.work,
                        plan.work6)
    for r in range(m):
        acc = 0.0
        for c in range(nv):
            acc += J[r, c] * (winv[c] * nu[c])
        t1[r] = acc
    _cholesky_solve(L, t1, tmp, a)
    for c in range(nv):
        acc = 0.0
        for r in range(m):
            acc += J[r, c] * a[r]
        jta[c] = acc
        p_nu[c] = winv[c] * (nu[c] - acc)
    if j == 0:
        for c in range(nv):
            grad_u[c] = p_nu[c]
    if not with_state:
        return
    controlled = j == 0
    u = plan.controls[n]
    for r in range(m):
        acc = e[r]
        if controlled:
            for c in range(nv):
                acc -= J[r, c] * (winv[c] * u[c])
        t1[r] = acc
    _cholesky_solve(L, t1, tmp, y)
    ay = 0.0
    for r in range(m):
        ay += a[r] * y[r]
        alphas[0, r] = y[r]
        alphas[1, r] = a[r]
    for c in range(nv):
        acc = u[c] if controlled else 0.0
        for r in range(m):
            acc += J[r, c] * y[r]
        w2[c] = winv[c] * acc
        lam[c] = dq[c] - jta[c]
    slope = plan.sub_damping[n, j, 1]
    count = 2
    scales[0], scales[1] = 1.0, -1.0
    if slope != 0.0:
        count = 3
        for r in range(m):
            alphas[2, r] = plan.sub_left[n, j, r]
        for c in range(nv):
            betas[2, c] = plan.sub_right[n, j, c]
        scales[2] = -ay * slope
    hessian_products(kin, model.task_rows, plan.sub_jac[n, j], alphas, betas, scales, count, lam,
                     plan.hess_work)


@njit(cache=True, fastmath=FAST, error_model="numpy")
def backward(plan, own, ahead, grad):  # type: ignore[no-untyped-def]
    """The exact adjoint (:func:`redundo.planner.adjoint.exact_gradient`): grad (N, nv) =
    dC/du from the last forward pass; *own*, *ahead* (N + 1, nv) are work arrays."""
    horizon = plan.window[1]
    steps = plan.corrections + 1
    nv = plan.weights.shape[0]
    _stage_adjoints(plan, own, ahead)
    lam = np.empty(nv)
    for c in range(nv):
        lam[c] = own[horizon, c]
    for n in range(horizon - 1, -1, -1):
        for j in range(steps - 1, -1, -1):
            _substep_adjoint(plan, n, j, lam, grad[n], not (n == 0 and j == 0))
        if n > 0:
            for c in range(nv):
                lam[c] += own[n, c] + ahead[n, c]


@njit(cache=True, fastmath=FAST, error_model="numpy")
def paper_backward(plan, grad):  # type: ignore[no-untyped-def]
    """Eq. 6's direction (:func:`redundo.planner.adjoint.paper_gradient`): Lambda_n = grad V_n
    + Lambda_{n+1}, g_n = P(q_n) (W d_{n+1} + dC_v/dd_{n+1} + Lambda_{n+1})."""
    model = plan.slot.model
    winv = model.winv
    horizon = plan.window[1]
    nv = winv.shape[0]
    m = plan.targets.shape[1]
    lam = np.zeros(nv)
    x = np.empty(nv)
    t1, tmp, a = np.empty(m), np.empty(m), np.empty(m)
    for n in range(horizon - 1, -1, -1):
        J, L = plan.sub_J[n, 0], plan.sub_L[n, 0]
        for c in range(nv):
            lam[c] += plan.grad[n + 1, c]
            x[c] = plan.weights[c] * plan.motion[n, c] + plan.velocity_grad[n, c] + lam[c]
        for r in range(m):
            acc = 0.0
            for c in range(nv):
                acc += J[r, c] * winv[c] * x[c]
            t1[r] = acc
        _cholesky_solve(L, t1, tmp, a)
        for c in range(nv):
            acc = 0.0
            for r in range(m):
                acc += J[r, c] * a[r]
            grad[n, c] = winv[c] * (x[c] - acc)

