"""The force QP on ProxSuite's dense API (redundo.physics.direct) gives the qpsolvers path's answers.

The default statics (``direct=True``: one reused, warm-started ProxSuite problem per contact
set, the points in arrays, the unchanged QP's answer reused) against the same statics through
qpsolvers (``direct=False``, rebuilt at every call), on the biped in single and double support,
Solo-12 on four and three feet, TALOS on its soles, the biped on a 15 degree slope, both
objectives: the same equilibrium and status, forces, torques, torque ratio, friction use and
CoP to the QP's tolerance (eps_abs = 1e-9 M g, so 1e-6 M g here); along whole runs too (the
warm starts), and on infeasible contact sets (no equilibrium either way, and the next feasible
step solved again). The points in arrays equal :func:`contact_points`' corner by corner.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from redundo.model.robot import Robot
from redundo.model.stance import stance
from redundo.model.state import Kinematics
from redundo.model.terrain import Terrain
from redundo.physics.contacts import contact_points, sole_corners
from redundo.physics.direct import ContactLayout
from redundo.physics.statics import (
    HORIZONTAL_WEIGHT,
    Statics,
    StaticsParameters,
    StaticsResult,
    generalized_gravity,
)
from redundo.scenarios import step_prep

SLOPE = math.radians(15.0)


def assert_same(a: StaticsResult, b: StaticsResult, statics: Statics) -> None:
    """*a* and *b* the same statics to the QP's tolerance."""
    weight, mu = statics.weight(), statics.friction
    assert (a.equilibrium, a.status) == (b.equilibrium, b.status)
    tol = 1e-6 * weight
    assert b.forces == pytest.approx(a.forces, abs=tol)
    assert b.point_forces == pytest.approx(a.point_forces, abs=tol)
    assert b.torques == pytest.approx(a.torques, abs=tol)  # the lever arms are < 1 m
    assert b.torque_ratio == pytest.approx(a.torque_ratio, abs=1e-6)
    if b.worst_joint != a.worst_joint and abs(a.torque_ratio) >= 1e-9:  # a tie (Solo-12's mirrored knees)
        j = statics.joint_names.index(b.worst_joint)
        assert abs(a.torques[j]) * statics._inverse_effort[j] == pytest.approx(a.torque_ratio, abs=1e-6)
    # |F_t| / (mu F_n) of the foot that uses the most: a force error e changes it by up to
    # 2 e / (mu F_n), large on a foot that carries little (Solo-12's third foot, 0.08 N of 24.5)
    pushing = a.forces[:, 2][a.forces[:, 2] > 1e-9 * weight]
    if len(pushing) and mu > 0:
        assert b.friction_use == pytest.approx(a.friction_use, abs=1e-9 + 2 * tol / (mu * pushing.min()))
    assert b.cop == pytest.approx(a.cop, abs=1e-6)
    assert b.vertical_force == pytest.approx(a.vertical_force, abs=tol)


def both(robot: Robot, terrain: Terrain | None = None, **parameters: object) -> tuple[Statics, Statics]:
    slow = Statics(robot, terrain, StaticsParameters(direct=False, **parameters))  # type: ignore[arg-type]
    fast = Statics(robot, terrain, StaticsParameters(**parameters))  # type: ignore[arg-type]
    assert fast._direct and not slow._direct
    return slow, fast


@pytest.fixture(scope="module")
def biped_prep(biped: Robot) -> list[np.ndarray]:
    """Every step of step-prep: double support, the CoM moving over the left sole."""
    return [np.array(s["q"]) for s in step_prep(biped).steps]


@pytest.fixture(scope="module")
def talos_prep(talos: Robot) -> list[np.ndarray]:
    return [np.array(s["q"]) for s in step_prep(talos, steps=600).steps]


def cases(robot: Robot, configurations: list[np.ndarray], contact_sets: list[tuple[str, ...]]):
    return [(q, c) for q in configurations for c in contact_sets]


@pytest.mark.parametrize("objective", ["force", "effort"])
def test_the_biped_single_and_double_support(biped, biped_prep, objective):
    slow, fast = both(biped, objective=objective)
    solved = 0
    for q, contacts in cases(biped, biped_prep[::7] + [stance(biped)], [("left", "right"), ("left",)]):
        a = slow.at(q, contacts)
        assert_same(a, fast.at(q, contacts), slow)
        solved += a.equilibrium
    assert solved > 10, "the comparison must include solved problems"


@pytest.mark.parametrize("objective", ["force", "effort"])
def test_solo12_on_four_and_three_feet(solo12, objective):
    slow, fast = both(solo12, objective=objective)
    names = solo12.spec.foot_names
    rng = np.random.default_rng(4)
    q0 = stance(solo12, tilt=0.0)
    outcomes = set()
    for _ in range(12):
        q = q0.copy()
        q[:2] += rng.uniform(-0.04, 0.04, 2)  # the base (so the CoM) moves over the feet
        q[7:] += rng.normal(0.0, 0.05, len(q) - 7)
        for contacts in (tuple(names), tuple(names[:3]), tuple(names[1:]), (names[0], names[2], names[3])):
            a = slow.at(q, contacts)
            assert_same(a, fast.at(q, contacts), slow)
            outcomes.add((len(contacts), a.equilibrium))
    assert (4, True) in outcomes and (3, True) in outcomes, outcomes


def test_talos_soles(talos, talos_prep):
    slow, fast = both(talos)
    for q, contacts in cases(talos, talos_prep[::40] + [stance(talos)], [("left", "right"), ("left",),
                                                                          ("right",)]):
        assert_same(slow.at(q, contacts), fast.at(q, contacts), slow)


@pytest.mark.parametrize("mu", [0.5, 0.27, 0.265, 0.1])
def test_a_slope(biped, mu):
    from redundo.scenarios.step_prep import stance_on

    terrain = Terrain.inclined(SLOPE)
    slow, fast = both(biped, terrain, friction=mu)
    q = stance_on(biped, terrain)
    for contacts in (("left", "right"), ("left",), ("right", "left")):
        a = slow.at(q, contacts)
        assert_same(a, fast.at(q, contacts), slow)
    assert slow.at(q, ("left", "right")).equilibrium == (mu > math.tan(SLOPE))


# ---------------------------------------------------------------- the exact active set
def kkt_excess(result: StaticsResult, statics: Statics, q: np.ndarray) -> tuple[float, float, float]:
    """(max |A x - b|, max(G x), stationarity) of *result*'s point forces x (units of M g) in
    the least-force QP at *q*: its equilibrium residual, its largest cone row, and how far P x
    is from the cone of the constraints' normals at x: the least
    |P x + A^T nu + G_W^T lambda| over nu free and lambda >= 0 (scipy's non-negative least
    squares; G_W the rows within 1e-9 of their bound): zero, to rounding, exactly where x is the
    QP's minimiser. Independent of how the statics solved it."""
    from scipy.optimize import nnls

    robot, weight, points = statics.robot, statics.weight(), result.points
    assert points is not None
    n, d, nb = len(points), points.dim, robot.base_nv
    x = result.point_forces[:, [0, 2] if robot.planar else [0, 1, 2]].reshape(-1) / weight
    A = points.jacobian.reshape(n * d, robot.nv)[:, :nb].T
    b = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), q)[:nb] / weight
    G = statics._cones(points)
    Px = np.tile([*[1.0 + HORIZONTAL_WEIGHT] * (d - 1), 1.0], n) * x
    working = G[G @ x >= -1e-9]
    _, stationarity = nnls(np.hstack([A.T, -A.T, working.T]), -Px)
    return float(np.abs(A @ x - b).max()), float((G @ x).max()), float(stationarity)


@pytest.mark.parametrize("name", ["biped", "solo12", "talos"])
def test_an_active_cone_is_solved_exactly_by_the_active_set(request, name):
    """Where a cone is active (step-prep moving the CoM over one sole: the other sole's
    corners would pull; on each sole alone, on Solo-12's sets of three feet), and on contact
    sets with no equilibrium (where the active set gives way to ProxSuite), the default
    statics takes the exact active set, ProxSuite never where there is an equilibrium
    (``active_set`` and ``proxsuite`` count each). Its answer meets the KKT conditions, checked
    independently (:func:`kkt_excess`): the equilibrium to 1e-10 M g, every cone row <= 1e-12
    M g, stationarity with non-negative multipliers to 1e-9; the same statics as ProxSuite's
    (active_set=False) and as qpsolvers' to the QP's tolerance."""
    robot: Robot = request.getfixturevalue(name)
    names = robot.spec.foot_names
    prep = ([np.array(s["q"]) for s in step_prep(robot).steps] if name != "talos"
            else request.getfixturevalue("talos_prep"))
    slow = Statics(robot, parameters=StaticsParameters(direct=False))
    fast = Statics(robot)
    proxsuite_only = Statics(robot, parameters=StaticsParameters(active_set=False))
    solved = 0
    # every foot, and every foot but one (Solo-12: its cones are active on three feet only)
    sets = [tuple(names)] + [tuple(n for n in names if n != lifted) for lifted in names]
    for q in prep:
        for contacts in sets:
            before = fast.proxsuite
            a, b, c = fast.at(q, contacts), proxsuite_only.at(q, contacts), slow.at(q, contacts)
            assert_same(c, a, slow)
            assert_same(b, a, slow)
            if a.equilibrium:
                assert fast.proxsuite == before, "an equilibrium ProxSuite found, not the active set"
                solved += 1
                residual, excess, stationarity = kkt_excess(a, fast, q)
                assert residual <= 1e-10 and excess <= 1e-12 and stationarity <= 1e-9, (
                    residual, excess, stationarity)
    assert fast.active_set >= 3, f"{fast.active_set} QPs with an active cone: the active set is not tested"
    assert proxsuite_only.active_set == 0 and solved > fast.active_set


@pytest.mark.parametrize("name", ["biped", "solo12"])
@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_the_active_set_s_answer_is_the_qp_s_everywhere(request, name, data):
    """At random joint angles (the contact points anywhere: a CoM over one corner, beside the
    soles, feet at other heights) on a random contact set, on level ground or a slope with a
    random friction: whenever the default statics finds an equilibrium, its forces meet the KKT
    conditions of the force QP (:func:`kkt_excess`: the equilibrium to 1e-10 M g, the cones to
    1e-12 M g, stationarity to 1e-9); it finds one exactly where ProxSuite does, with the same
    forces to the QP's tolerance. (Of such draws about 40 % have an equilibrium, 3-8 % an active
    cone.) An objective compared with ProxSuite's would prove nothing: its answer, feasible to
    1e-9 only, may cost less than the minimiser (by 2.3e-9 in one draw)."""
    robot: Robot = request.getfixturevalue(name)
    names = robot.spec.foot_names
    u = data.draw(arrays(float, len(robot.actuated_q), elements=st.floats(0.05, 0.95)), label="u")
    q = stance(robot).copy()
    q[robot.actuated_q] = robot.joint_lower + u * (robot.joint_upper - robot.joint_lower)
    subset = data.draw(st.lists(st.sampled_from(names), min_size=1, max_size=len(names), unique=True),
                       label="contacts")
    slope = data.draw(st.sampled_from([0.0, math.radians(10.0)]), label="slope")
    mu = data.draw(st.floats(0.05, 1.0), label="mu")
    terrain = Terrain.inclined(slope) if slope else Terrain()
    fast = Statics(robot, terrain, StaticsParameters(friction=mu))
    proxsuite_only = Statics(robot, terrain, StaticsParameters(friction=mu, active_set=False))
    a, b = fast.at(q, tuple(subset)), proxsuite_only.at(q, tuple(subset))
    assert a.equilibrium == b.equilibrium, (a.status, b.status)
    if a.equilibrium:
        assert_same(b, a, fast)
        residual, excess, stationarity = kkt_excess(a, fast, q)
        assert residual <= 1e-10 and excess <= 1e-12 and stationarity <= 1e-9, (
            residual, excess, stationarity)


def test_the_active_set_gives_way_to_proxsuite(monkeypatch, biped, biped_prep):
    """With no pass allowed, every QP with an active cone goes to ProxSuite: the same answers."""
    from redundo.physics import direct

    monkeypatch.setattr(direct, "ACTIVE_SET_PASSES", -10_000)
    slow, fast = both(biped)
    for q in biped_prep[::10]:
        assert_same(slow.at(q, ("left", "right")), fast.at(q, ("left", "right")), slow)
    assert fast.active_set == 0 and fast.unconstrained < len(biped_prep[::10])


@pytest.mark.parametrize("direct", [True, False])
def test_a_configuration_that_is_not_finite_or_of_another_size_is_refused(biped, direct):
    """(Before, a NaN configuration came back as an equilibrium with NaN forces on the fast path;
    with NaN-safe checks alone it spent 40 s in ProxSuite's iterations, on either path.)"""
    from redundo.errors import InputError

    statics = Statics(biped, parameters=StaticsParameters(direct=direct))
    q = stance(biped).copy()
    q[2] = np.nan
    with pytest.raises(InputError, match=r"(?s)statics' configuration .*non-finite entries \(at \[2\]\)"):
        statics.at(q, ("left", "right"))
    with pytest.raises(InputError, match=r"statics' configuration has shape \(3,\); this robot needs \(9,\)"):
        statics.at(np.zeros(3), ("left", "right"))
    assert statics.at(list(stance(biped)), ("left", "right")).equilibrium  # a list is a configuration too


def test_the_compiled_checks_let_no_nan_through():
    """numba's max(0.0, nan) is 0.0: the compiled statics' residuals and cone excesses take the
    larger value with a NaN winning, so that a NaN fails every check."""
    from redundo.law.kernel import statics as compiled

    nan = float("nan")
    assert math.isnan(compiled._worse(0.0, nan)) and math.isnan(compiled._worse(nan, 1.0))
    assert compiled._worse(1.0, 2.0) == 2.0 and compiled._worse(2.0, 1.0) == 2.0


@pytest.mark.parametrize("objective", ["force", "effort"])
@pytest.mark.parametrize("direct", [True, False])
def test_no_foot_on_the_ground_is_no_equilibrium(solo12, objective, direct):
    result = Statics(solo12, parameters=StaticsParameters(objective=objective, direct=direct)).at(
        stance(solo12), ())
    assert (result.equilibrium, result.status) == (False, "no foot on the ground")
    assert result.forces.shape == (4, 3) and not np.any(result.forces)


def test_active_set_is_a_flag(biped):
    from redundo.errors import InputError

    with pytest.raises(InputError, match="active_set = 1: must be True or False"):
        StaticsParameters(active_set=1)  # type: ignore[arg-type]


def test_along_a_run_with_infeasible_steps_between(solo12, biped, biped_prep):
    """Warm starts over consecutive steps, and a problem rebuilt after an infeasible one."""
    slow, fast = both(biped)
    for q in biped_prep:
        assert_same(slow.at(q, ("left", "right")), fast.at(q, ("left", "right")), slow)
    slow, fast = both(solo12)
    names = solo12.spec.foot_names
    q = stance(solo12)
    for contacts in (tuple(names), (names[0],), tuple(names), (names[0],), tuple(names)):
        a = slow.at(q, contacts)
        b = fast.at(q, contacts)
        assert_same(a, b, slow)
        assert a.equilibrium == (len(contacts) == 4)
        q = q.copy()
        q[0] += 1e-3  # another configuration: solved, not reused


def test_the_unchanged_qp_reuses_its_answer_and_a_payload_is_seen(biped):
    statics = Statics(biped)
    q = stance(biped)
    first = statics.at(q, ("left", "right"))
    again = statics.at(q.copy(), ("left", "right"))
    assert again is first and statics.reused == 1
    with pytest.raises(ValueError):
        first.forces[0, 0] = 1.0  # read-only: the same result is handed out again
    other = statics.at(q, ("left",))  # other contacts: solved
    assert other is not first and statics.reused == 1
    model = biped.model
    saved = model.inertias[1].copy()
    try:
        model.inertias[1] = pin.Inertia(saved.mass + 5.0, saved.lever, saved.inertia)
        heavier = statics.at(q, ("left", "right"))
        assert heavier is not first and statics.reused == 1
        assert heavier.vertical_force == pytest.approx(first.vertical_force + 5.0 * 9.81, rel=1e-9)
        assert_same(Statics(biped, parameters=StaticsParameters(direct=False)).at(q, ("left", "right")),
                    heavier, statics)
    finally:
        model.inertias[1] = saved


@pytest.mark.parametrize("name", ["biped", "solo12", "talos"])
def test_the_points_in_arrays_are_contact_points_corner_by_corner(request, name):
    robot: Robot = request.getfixturevalue(name)
    rng = np.random.default_rng(1)
    model, data = robot.model, robot.model.createData()
    corners = sole_corners(robot)
    names = robot.spec.foot_names
    for terrain in (Terrain(), Terrain.inclined(SLOPE)):
        for _ in range(3):
            q = pin.integrate(model, pin.neutral(model), rng.normal(0.0, 0.6, robot.nv))
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            frames = robot.feet_frames
            position = np.array([data.oMf[f].translation for f in frames])
            rotation = np.array([data.oMf[f].rotation for f in frames])
            jacobian = np.array([pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED)
                                 for f in frames])
            for contacts in (tuple(names), tuple(names[:1]), tuple(reversed(names))):
                expected = contact_points(robot, contacts, position, rotation, jacobian, terrain, corners)
                feet = [names.index(c) for c in contacts]
                layout = ContactLayout(robot, contacts, corners, terrain, 0.5, 8)
                got = layout.points(position[feet], None if robot.planar else rotation[feet], jacobian[feet])
                for field in ("foot", "position", "normal", "tangent", "jacobian"):
                    assert getattr(got, field).shape == getattr(expected, field).shape, field
                    assert getattr(got, field) == pytest.approx(getattr(expected, field), abs=1e-12), field


def test_unknown_contacts_are_refused_on_the_fast_path_too(biped):
    from redundo.errors import InputError

    with pytest.raises(InputError, match="not feet of the spec"):
        Statics(biped).at(stance(biped), ("left", "nose"))


# ---------------------------------------------------------------- the controller's kinematics
@pytest.mark.parametrize("name", ["biped", "solo12"])
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_gravity_from_the_com_jacobian_is_pinocchio_s(request, name, data):
    """g(q) = -M J_c(q)^T gravity (generalized_gravity) equals computeGeneralizedGravity (RNEA at
    rest) at random configurations: the biped's planar composite base (x, z, pitch), Solo-12's
    free flyer (a quaternion; the Jacobians' LOCAL angular rows, as g's); also a gravity that
    is not vertical. Tolerance 1e-13 M g [N m]: the two sum the same terms in other orders
    (2000 draws of each robot differ by at most 1.3e-15 M g), while a wrong sign, a missing
    body or a velocity convention mixed up is of the order of M g times a lever arm."""
    robot: Robot = request.getfixturevalue(name)
    model = robot.model
    pdata = model.createData()
    v = data.draw(arrays(float, robot.nv, elements=st.floats(-3.0, 3.0)), label="v")
    q = pin.integrate(model, pin.neutral(model), v)  # the base anywhere, turned; joints past their limits
    gravity = data.draw(st.sampled_from([np.array([0.0, 0.0, -9.81]), np.array([1.2, -0.7, -9.7])]),
                        label="gravity")
    saved = model.gravity.copy()
    try:
        model.gravity = pin.Motion(gravity, np.zeros(3))
        expected = pin.computeGeneralizedGravity(model, pdata, q).copy()
        pin.computeJointJacobians(model, pdata, q)
        jcom = pin.jacobianCenterOfMass(model, pdata, q, False).copy()
    finally:
        model.gravity = saved
    mass = float(pin.computeTotalMass(model))
    got = generalized_gravity(jcom, mass, gravity)
    tol = 1e-13 * mass * float(np.linalg.norm(gravity))
    assert float(np.max(np.abs(got - expected))) <= tol, (name, q.tolist(), got - expected)


@pytest.mark.parametrize("name", ["biped", "solo12"])
def test_the_statics_on_the_controller_s_kinematics_is_the_same(request, name):
    """Statics.at with a controller readout's kinematics (no Pinocchio pass of its own) gives
    the answers of its own passes, to rounding, along the controller's steps in double and
    single support; kinematics of another configuration array or another model are ignored."""
    from redundo.law.controller import Controller
    from redundo.law.parameters import Target
    from redundo.model.task import task_of
    from redundo.objective.support import support_from_feet
    from redundo.simulation.plant import copy_robot

    robot: Robot = request.getfixturevalue(name)
    names = robot.spec.foot_names
    controller = Controller(robot)
    q0 = stance(robot)
    controller.reset(q0)
    state = controller.state()
    region = support_from_feet(robot.spec, state.feet_position, tuple(names),
                               None if robot.planar else state.feet_rotation)
    target = Target(task_of(robot.spec, state.feet_position), region)  # the feet stay, the CoM moves
    own, given_ = Statics(robot), Statics(robot)
    used = 0
    for k in range(40):
        readout = controller.readout(target)
        step = controller.step(target)
        assert readout.kinematics is not None and readout.kinematics.q is step.q
        for contacts in (tuple(names), tuple(names[:1])):
            a = own.at(step.q, contacts)
            b = given_.at(step.q, contacts, readout.kinematics)
            assert (a.equilibrium, a.status) == (b.equilibrium, b.status), (k, contacts)
            tol = 1e-11 * own.weight()
            for field in ("forces", "torques", "point_forces", "cop"):
                assert getattr(b, field) == pytest.approx(getattr(a, field), abs=tol), (k, contacts, field)
            assert b.points is not None and a.points is not None
            assert b.points.jacobian == pytest.approx(a.points.jacobian, abs=1e-12)
            used += 1
    assert used == 80
    # not this q's (a copy of it) or not this model's: ignored (the passes run again)
    readout = controller.readout(target)
    q = np.array(controller.q)
    other = Statics(copy_robot(robot))
    moved = readout.kinematics._replace(com_jacobian=np.zeros_like(readout.kinematics.com_jacobian))  # type: ignore[union-attr]
    assert Statics(robot).at(q, tuple(names), moved).vertical_force == pytest.approx(own.weight(), rel=1e-9)
    assert other.at(controller.q, tuple(names), moved).vertical_force == pytest.approx(own.weight(), rel=1e-9)
    # and used when it is: the zeroed CoM Jacobian says "no gravity" (the robot weighs nothing)
    assert Statics(robot).at(controller.q, tuple(names), moved).vertical_force == pytest.approx(0.0, abs=1e-9)


def test_a_solved_result_s_arrays_are_read_only_and_it_pickles_as_a_plain_result(solo12):
    """A least-force answer's arrays are the compiled buffer's blocks, made when first read:
    read-only, the same each time read; pickled or copied, it is a plain StaticsResult with the
    same values (a sweep's worker hands its results back so)."""
    import copy
    import pickle

    result = Statics(solo12).at(stance(solo12), tuple(solo12.spec.foot_names))
    assert result.equilibrium and repr(result).startswith("StaticsResult(equilibrium=True")
    assert result.forces is result.forces and result.points is result.points
    for name in ("forces", "torques", "cop", "point_forces"):
        assert not getattr(result, name).flags.writeable, name
    assert result.points is not None and not result.points.jacobian.flags.writeable
    assert float(result.forces[:, 2].sum()) == pytest.approx(result.vertical_force, rel=1e-12)
    for other in (pickle.loads(pickle.dumps(result)), copy.deepcopy(result)):
        assert type(other) is StaticsResult
        for name in ("equilibrium", "status", "contacts", "torque_ratio", "worst_joint", "friction_use",
                     "vertical_force"):
            assert getattr(other, name) == getattr(result, name), name
        for name in ("forces", "torques", "cop", "point_forces"):
            assert np.array_equal(getattr(other, name), getattr(result, name)), name
        assert other.points is not None and np.array_equal(other.points.jacobian, result.points.jacobian)


@pytest.mark.parametrize("name", ["biped", "solo12"])
@pytest.mark.parametrize("objective", ["force", "effort"])
def test_many_configurations_at_once_are_each_one_s(request, name, objective):
    """Statics.at_many (a run's kept steps) gives, configuration by configuration, what at()
    gives from the same kinematics called in the same order: the same values exactly (the same
    compiled arithmetic; the active set's passes, ProxSuite's warm starts in the same order)
    along the controller's steps, on contact sets with inactive cones, active ones (the active
    set, in the compiled loop once the contact set's cones are known) and no equilibrium (zero
    forces and torques, the status kept). The effort objective's
    QPs go to ProxSuite, whose answers to the same data differ by rounding between two problem
    instances: equal to its tolerance."""
    from redundo.law.controller import Controller
    from redundo.law.parameters import Target
    from redundo.model.task import task_of
    from redundo.objective.support import support_from_feet

    robot: Robot = request.getfixturevalue(name)
    names = robot.spec.foot_names
    controller = Controller(robot)
    controller.reset(stance(robot))
    state = controller.state()
    region = support_from_feet(robot.spec, state.feet_position, tuple(names[:1]),
                               None if robot.planar else state.feet_rotation)
    target = Target(task_of(robot.spec, state.feet_position), region)  # the CoM moves over one foot
    qs, read = [], []
    for _ in range(60):
        kinematics = controller.readout(target).kinematics
        assert kinematics is not None
        step = controller.step(target)
        qs.append(step.q)
        read.append([a.copy() for a in (kinematics.com_jacobian, kinematics.feet_placement,
                                        kinematics.feet_jacobian)])
    stacks = [np.array(column) for column in zip(*read, strict=True)]
    parameters = StaticsParameters(objective=objective)
    one, many = Statics(robot, parameters=parameters), Statics(robot, parameters=parameters)
    held = {True: 0, False: 0}
    in_python = [0]
    cone_active = many._cone_active

    def counted(*args):  # type: ignore[no-untyped-def]
        before = many.active_set
        result = cone_active(*args)
        in_python[0] += many.active_set - before  # an active set solved in Python
        return result

    many._cone_active = counted  # type: ignore[method-assign]
    for contacts in [tuple(names)] + [tuple(n for n in names if n != lifted) for lifted in names]:
        found = many.at_many(qs, contacts, *stacks)
        for i, q in enumerate(qs):
            a = one.at(q, contacts, Kinematics(q, robot.model, stacks[1][i], stacks[2][i], stacks[0][i]))
            assert (bool(found.equilibrium[i]), found.status[i]) == (a.equilibrium, a.status), (contacts, i)
            if objective == "force":
                assert (found.torque_ratio[i], found.friction_use[i]) == (a.torque_ratio, a.friction_use)
                assert np.array_equal(found.torques[i], a.torques)
                assert np.array_equal(found.forces[i], a.forces)
            else:  # ProxSuite's answers differ by rounding from one problem instance to another
                tol = 1e-6 * one.weight()
                assert found.torque_ratio[i] == pytest.approx(a.torque_ratio, abs=1e-6)
                assert found.friction_use[i] == pytest.approx(a.friction_use, abs=1e-6)
                assert found.torques[i] == pytest.approx(a.torques, abs=tol)
                assert found.forces[i] == pytest.approx(a.forces, abs=tol)
            held[a.equilibrium] += 1
    assert (many.active_set, many.proxsuite, many.unconstrained) == (one.active_set, one.proxsuite,
                                                                      one.unconstrained)
    assert held[True] and held[False], held
    if objective == "force":  # the compiled loop's active set (its cones known) and Python's
        assert many.active_set > in_python[0], (many.active_set, in_python[0])


def test_many_configurations_need_their_kinematics_stacked(biped):
    from redundo.errors import InputError

    q = stance(biped)
    controller_free = Statics(biped)
    nv = biped.nv
    good = (np.zeros((2, 3, nv)), np.tile(np.eye(4), (2, 2, 1, 1)), np.zeros((2, 2, 6, nv)))
    with pytest.raises(InputError, match=rf"statics of 2 configurations: kinematics of shape \(1, 3, {nv}\); "
                                         rf"valid: \(2, 3, {nv}\)"):
        controller_free.at_many([q, q], ("left", "right"), good[0][:1], *good[1:])
    bad = q.copy()
    bad[1] = np.inf
    with pytest.raises(InputError, match=r"(?s)configuration 1 \(of 2\) = .*non-finite entries \(at \[1\]\)"):
        controller_free.at_many([q, bad], ("left", "right"), *good)
    with pytest.raises(InputError, match=r"not feet of the spec"):
        controller_free.at_many([q, q], ("left", "nose"), *good)


@settings(max_examples=60, deadline=None)
@given(dim=st.sampled_from([2, 3]), n=st.integers(1, 8), faces=st.integers(3, 12), mu=st.floats(0.0, 2.0),
       data=st.data())
def test_the_compiled_cones_are_cone_matrix_s(dim, n, faces, mu, data):
    """The compiled statics' loop makes its cones' G itself (cones_into): cone_matrix's, bit for
    bit, for any normals, tangents, pyramid and friction."""
    from redundo.law.kernel import statics as compiled
    from redundo.physics.direct import cone_matrix, pyramid

    values = st.floats(-1.0, 1.0)
    normals = data.draw(arrays(float, (n, dim), elements=values), label="normals")
    tangent = data.draw(arrays(float, (n, dim - 1, dim), elements=values), label="tangents")
    directions, mu_face = pyramid(dim, mu, faces)
    expected = cone_matrix(normals, tangent, directions, mu_face)
    G = np.full(expected.shape, np.nan)
    compiled.cones_into(normals, tangent.reshape(-1), np.ascontiguousarray(directions), mu_face, G)
    assert np.array_equal(G.view(np.int64), expected.view(np.int64))  # the zeros' signs too
