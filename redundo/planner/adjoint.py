"""Backward passes: the gradient of the discrete cost with respect to the controls.

Write the cost as C = sum_n l_n(q_{n-1}, q_n) with l_n = V_n(q_n) + 1/2 d_n^T W d_n, and
q_{n+1} = F_n(q_n, u_n) the sub-steps of one step (:mod:`redundo.planner.problem`).

**Exact** (:func:`exact_gradient`): the discrete adjoint of the problem as implemented.
With G_n = dC/dq_n (q_n moved, the later states following),

.. math::

    G_N = \\partial_2 l_N, \\qquad
    G_n = \\partial_2 l_n + \\partial_1 l_{n+1} + (\\partial F_n / \\partial q_n)^T G_{n+1},
    \\qquad \\frac{\\partial C}{\\partial u_n} = (\\partial F_n / \\partial u_n)^T G_{n+1},

where the transposed Jacobians of F_n are applied sub-step by sub-step
(:meth:`~redundo.planner.problem.SubStep.backward`), through dJ/dq
(:class:`~redundo.planner.kinematics.TaskHessian`): J_W+, P and the damping all depend on
q. No Hessian of V is needed: the gradient of C needs grad V only (the second derivatives
of V would enter a Newton method, not the gradient).

**Paper** (:func:`paper_gradient`): eq. 6, which neglects how J^R and N (here A and P)
depend on q, and with them how a step's motion depends on where it starts. Its adjoint
only accumulates the penalty's gradient backwards from lambda(T) = 0, and the control's
gradient keeps the direct effect of u on the step's own kinetic term:

.. math::

    \\Lambda_N = \\nabla V_N(q_N), \\qquad \\Lambda_n = \\nabla V_n(q_n) + \\Lambda_{n+1},
    \\qquad g_n = P(q_n)\\,(W d_{n+1} + \\partial C_v/\\partial d_{n+1} + \\Lambda_{n+1}).

Its zero is eq. 5's u = (N^T W N)^-1 N^T (-W J^R xdot + lambda) with lambda = -Lambda.
It is not the gradient of C: a line search along -g stops once -g is no longer a
descent direction.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .problem import PlanProblem, Rollout

__all__ = ["exact_gradient", "paper_gradient", "ADJOINTS"]


def exact_gradient(problem: PlanProblem, rollout: Rollout) -> np.ndarray:
    """dC/du (N, nv) by the exact discrete adjoint (see the module doc)."""
    own, ahead = problem.stage_gradients(rollout.breakdown)
    grad = np.empty(problem.control_shape)
    adjoint = own[-1].copy()  # G_N
    for n in range(problem.horizon - 1, -1, -1):
        subs = rollout.substeps[n]
        lam = adjoint
        for j in range(len(subs) - 1, -1, -1):
            # q_0 is given: its own adjoint is never needed
            lam_prev, grad_u = subs[j].backward(lam, problem, with_state=not (n == 0 and j == 0))
            if j == 0:
                assert grad_u is not None  # the controlled sub-step always has P
                grad[n] = grad_u
            lam = lam_prev if lam_prev is not None else lam
        if n > 0:
            adjoint = own[n] + ahead[n] + lam
    return grad


def paper_gradient(problem: PlanProblem, rollout: Rollout) -> np.ndarray:
    """The gradient direction of eq. 5-6 (N, nv) (see the module doc)."""
    penalties = rollout.breakdown.penalties
    breakdown = rollout.breakdown
    # the step's own motion cost: W d_{n+1} and the velocity penalty's derivative
    motion_cost = problem.weights * breakdown.motions + breakdown.velocity_gradient
    grad = np.empty(problem.control_shape)
    lam = np.zeros(problem.robot.nv)
    for n in range(problem.horizon - 1, -1, -1):
        lam = lam + penalties[n + 1].gradient
        projector = rollout.substeps[n][0].projector
        assert projector is not None
        grad[n] = projector @ (motion_cost[n] + lam)
    return grad


ADJOINTS: dict[str, Callable[[PlanProblem, Rollout], np.ndarray]] = {
    "exact": exact_gradient,
    "paper": paper_gradient,
}
