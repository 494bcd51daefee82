"""``python -m redundo.law.kernel``: compile (and cache) the on-line law's kernel now.

The law's functions are compiled here, the statics' (:mod:`redundo.law.kernel.statics`, a
fifth of the whole) beside them in a second process (``--statics``), which shares no compiled
function with the first: on a machine of two cores or more the compile's wall time is the
law's alone. Where that process cannot run or fails, the statics are compiled here after the
law.
"""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np

from . import CACHE_DIR, mark_compiled


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv == ["--statics"]:
        _statics()
        return 0
    if argv:
        print(f"usage: python -m redundo.law.kernel (compile the kernel now); unknown arguments {argv}",
              file=sys.stderr)
        return 2
    start = time.perf_counter()
    helper: subprocess.Popen[str] | None
    try:
        helper = subprocess.Popen([sys.executable, "-m", "redundo.law.kernel", "--statics"],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    except OSError:
        helper = None
    try:
        _law()
    except BaseException:  # an error or Ctrl-C: the helper goes too
        if helper is not None:
            helper.kill()
            helper.wait()
        raise
    failed = helper is None
    if helper is not None:
        _, errors = helper.communicate()
        if helper.returncode != 0:
            print(f"redundo: the statics' compile beside the law's failed (status {helper.returncode}); "
                  f"compiling them here:\n{errors.strip()}", file=sys.stderr)
            failed = True
    if failed:
        _statics()
    mark_compiled()
    seconds = time.perf_counter() - start
    print(f"redundo: the on-line law is compiled ({seconds:.1f} s; cached in {CACHE_DIR})")
    return 0


def _law() -> None:
    """The controller's functions: every family, on the compiled kinematics and Pinocchio's."""
    from ...model.robot import load_robot
    from ...model.stance import stance
    from ...model.terrain import Terrain
    from ...objective.objective import gait_objective, tracking_objective
    from ...objective.support import support_from_feet
    from ..controller import Controller
    from ..parameters import LawParameters, Target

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


def _statics() -> None:
    """The statics' functions, for the arrays a run hands them: the kinematics a controller
    reads (here from Pinocchio's passes, in arrays of the controller's types: float64,
    C-contiguous, writable), one configuration's and a run's kept steps' stacked."""
    import pinocchio as pin

    from ...model.robot import load_robot
    from ...model.stance import stance
    from ...model.state import Kinematics
    from ...physics.statics import Statics, StaticsParameters  # compiles redundo.law.kernel.statics

    robot = load_robot()
    q = stance(robot)
    model = robot.model
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    frames = robot.feet_frames
    world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    read = Kinematics(q, model, np.array([data.oMf[f].homogeneous for f in frames]),
                      np.array([pin.getFrameJacobian(model, data, f, world) for f in frames]),
                      np.array(pin.jacobianCenterOfMass(model, data, q)))
    names = robot.spec.foot_names
    for least in ("force", "effort"):
        Statics(robot, parameters=StaticsParameters(objective=least)).at(q, names)
    # a run's statics read the controller's kinematics (read_contacts)
    Statics(robot).at(q, names, read)
    # and a run's kept steps, many at once (read_and_solve_from)
    stacked = (np.array([a]) for a in (read.com_jacobian, read.feet_placement, read.feet_jacobian))
    Statics(robot).at_many([q], names, *stacked)
    # and solve a QP with an active cone by the active set, its answer checked: no configuration
    # here has one, so these two are compiled for the types a run hands them
    from numba import types

    from . import statics
    from .records import CONTACTS_TYPE

    vector, matrix, real = types.float64[::1], types.float64[:, ::1], types.float64
    statics.active_set.compile((CONTACTS_TYPE, matrix, real, vector, types.int64, real))
    statics.check_forces.compile((CONTACTS_TYPE, vector, matrix, real, real, vector))


if __name__ == "__main__":
    raise SystemExit(main())
