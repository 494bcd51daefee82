"""``python -m redundo.law.kernel``: compile (and cache) the on-line law's kernel now."""

from __future__ import annotations

import time

import numpy as np

from . import CACHE_DIR, mark_compiled


def main() -> int:
    from ...model.robot import load_robot
    from ...model.stance import stance
    from ...model.terrain import Terrain
    from ...objective.objective import gait_objective, tracking_objective
    from ...objective.support import support_from_feet
    from ..controller import Controller
    from ..parameters import LawParameters, Target

    start = time.perf_counter()
    robot = load_robot()
    objective = tracking_objective(gait_objective(robot, Terrain.with_step(0.3, 0.05), massless_legs=True),
                                   robot, robot.neutral() * 0 + 1.0, 1.0)
    q = stance(robot)
    # every family on the compiled kinematics, on Pinocchio's passes, and with a second CoM
    # term (the Python path: Pinocchio's passes, the kernel's rows and finish)
    for kinematics, extra in (("compiled", False), ("pinocchio", False), ("compiled", True)):
        controller = Controller(robot, objective.with_constraint(objective.constraints[0]) if extra
                                else objective, LawParameters(dt=0.005), kinematics=kinematics)
        controller.reset(q)
        state = controller.state()
        target = Target(state.task, support_from_feet(robot.spec, state.feet_position, robot.spec.foot_names),
                        posture=q)
        for _ in range(3):
            controller.step(target)
    from ...physics.statics import Statics, StaticsParameters  # compiles redundo.law.kernel.statics

    for least in ("force", "effort"):
        Statics(robot, parameters=StaticsParameters(objective=least)).at(q, robot.spec.foot_names)
    # a run's statics read the controller's kinematics (read_contacts)
    read = controller.readout(target).kinematics
    assert read is not None
    Statics(robot).at(controller.q, robot.spec.foot_names, read)
    # and a run's kept steps, many at once (read_and_solve_from)
    stacked = (np.array([a]) for a in (read.com_jacobian, read.feet_placement, read.feet_jacobian))
    Statics(robot).at_many([controller.q], robot.spec.foot_names, *stacked)
    # and solve a QP with an active cone by the active set, its answer checked: no configuration
    # here has one, so these two are compiled for the types a run hands them
    from numba import types

    from . import statics
    from .records import CONTACTS_TYPE

    vector, matrix, real = types.float64[::1], types.float64[:, ::1], types.float64
    statics.active_set.compile((CONTACTS_TYPE, matrix, real, vector, types.int64, real))
    statics.check_forces.compile((CONTACTS_TYPE, vector, matrix, real, real, vector))
    mark_compiled()
    seconds = time.perf_counter() - start
    print(f"redundo: the on-line law is compiled ({seconds:.1f} s; cached in {CACHE_DIR})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
