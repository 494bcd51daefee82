"""The off-line optimal planner (section 2, eq. 2 and 4-6) and on-line tracking of its plan.

Over a whole feet trajectory, the planner chooses the null-space motion that minimises
the sum of V(q) + 1/2 dq^T W dq, where the on-line law is one-step greedy:

- :mod:`~redundo.planner.problem`: the discrete problem (forward pass, cost), the readable oracle;
- :mod:`~redundo.planner.compiled`: the same problem on the compiled engine (what plans run on),
  with a window, a free start and a terminal term;
- :mod:`~redundo.planner.kinematics`: dJ/dq of the feet task, for the exact adjoint;
- :mod:`~redundo.planner.adjoint`: backward passes, exact and the paper's eq. 6;
- :mod:`~redundo.planner.solvers`: the gradient method with a line search, and L-BFGS;
- :mod:`~redundo.planner.setup`: a scenario's trajectory and the on-line law's run on it;
- :mod:`~redundo.planner.plan`: a plan of a scenario, and its document;
- :mod:`~redundo.planner.periodic`: one steady cycle of a gait with a periodic boundary, reused;
- :mod:`~redundo.planner.mpc`: the receding horizon (``simulate --mpc``);
- :mod:`~redundo.planner.planfile`: the plan file (JSON, ``format`` 1);
- :mod:`~redundo.planner.tracking`: the on-line law with a cost on the distance to the plan;
- :mod:`~redundo.planner.plots`: the figure;
- :mod:`~redundo.planner.command`: ``redundo plan`` and ``simulate --track``;
- :mod:`~redundo.planner.names`: the choices the command line offers, by name.

The core (everything outside this package) does not import it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy import lazy_exports

# The names below are loaded when first read (PEP 562): importing the package, or
# redundo.planner.command to build ``redundo``'s parser, does not load the compiled law.
_EXPORTS = {
    "ADJOINTS": "adjoint", "exact_gradient": "adjoint", "paper_gradient": "adjoint",
    "PlanError": "errors", "PlanFileError": "errors", "Plan": "plan", "make_plan": "plan",
    "PlanFile": "planfile", "read_plan": "planfile", "write_plan": "planfile",
    "CostBreakdown": "problem", "PlanProblem": "problem", "Rollout": "problem", "PLANNABLE": "names",
    "PlanningSetup": "setup", "run_online": "setup", "scenario_setup": "setup",
    "PlanResult": "solvers", "SolverParameters": "solvers", "gradient_method": "solvers",
    "lbfgs": "solvers", "solve": "solvers", "track_plan": "tracking",
}

__all__ = [
    "ADJOINTS", "exact_gradient", "paper_gradient", "PlanError", "PlanFileError", "Plan", "make_plan",
    "PlanFile", "read_plan", "write_plan", "CostBreakdown", "PlanProblem", "Rollout", "PLANNABLE",
    "PlanningSetup", "run_online", "scenario_setup", "PlanResult", "SolverParameters", "gradient_method",
    "lbfgs", "solve", "track_plan",
]


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, __all__)


if TYPE_CHECKING:  # for type checkers and IDEs: the same names, imported eagerly
    from .adjoint import ADJOINTS, exact_gradient, paper_gradient
    from .errors import PlanError, PlanFileError
    from .names import PLANNABLE
    from .plan import Plan, make_plan
    from .planfile import PlanFile, read_plan, write_plan
    from .problem import CostBreakdown, PlanProblem, Rollout
    from .setup import PlanningSetup, run_online, scenario_setup
    from .solvers import PlanResult, SolverParameters, gradient_method, lbfgs, solve
    from .tracking import track_plan
