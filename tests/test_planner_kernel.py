"""The planner's compiled twins of Pinocchio (issue 15): forward kinematics, world joint
Jacobians, the CoM and its Jacobian (redundo.law.kernel.kinematics); q (+) v, q1 (-) q0 and
their derivatives (redundo.law.kernel.lie); and the dJ/dq products of the exact adjoint
(redundo.law.kernel.hessian) against TaskHessian.

On the robots of urdf/ (the planar biped's composite base, Solo-12's free flyer, TALOS's
legs) and on a model built here with every joint kind the planner knows (revolute and
prismatic about x, y, z and an unaligned axis, unbounded revolute joints, a composite with
placements inside it), at random configurations (hypothesis).
"""

from __future__ import annotations

from math import factorial

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from redundo.law.kernel import hessian, kinematics, lie
from redundo.law.tree import TreeError, kinematic_tree
from redundo.model.robot import URDF_DIR, load_robot
from redundo.model.stance import stance
from redundo.model.state import compute_state
from redundo.planner.kinematics import TaskHessian

SETTINGS = settings(deadline=None, max_examples=15,
                    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])


def every_kind() -> tuple[pin.Model, list[int]]:
    """A free-flying tree with every joint kind the planner knows, and a frame at its tips."""
    rng = np.random.default_rng(7)
    model = pin.Model()

    def placement() -> pin.SE3:
        return pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3) * 0.2)

    def body(joint: int) -> None:
        model.appendBodyToJoint(joint, pin.Inertia(rng.uniform(0.5, 2.0), rng.normal(size=3) * 0.1,
                                                   np.eye(3) * 0.01), pin.SE3.Identity())

    root = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root")
    body(root)
    composite = pin.JointModelComposite(3)
    composite.addJoint(pin.JointModelRZ(), placement())
    composite.addJoint(pin.JointModelPY(), placement())
    composite.addJoint(pin.JointModelRevoluteUnaligned(0.0, 0.6, 0.8), placement())
    chains = [
        [pin.JointModelRX(), pin.JointModelRY(), pin.JointModelPZ()],
        [pin.JointModelPrismaticUnaligned(0.6, 0.0, 0.8), pin.JointModelRUBZ(), pin.JointModelRZ()],
        [composite, pin.JointModelRUBX(), pin.JointModelPX()],
    ]
    tips = []
    for k, chain in enumerate(chains):
        parent = root
        for i, joint in enumerate(chain):
            parent = model.addJoint(parent, joint, placement(), f"joint_{k}_{i}")
            body(parent)
        tips.append(model.addFrame(pin.Frame(f"tip_{k}", parent, 0, placement(), pin.FrameType.OP_FRAME)))
    return model, tips


def random_configuration(model: pin.Model, rng: np.random.Generator) -> np.ndarray:
    q = pin.neutral(model)
    return pin.integrate(model, q, rng.normal(size=model.nv))


def kinematics_of(model: pin.Model, frames: list[int], feet: list[int] | None = None):
    tree = kinematic_tree(model, frames, frames if feet is None else feet)
    return tree.record, tree.fields


def models():
    model, tips = every_kind()
    out = [("every kind", model, tips)]
    for spec in ("planar_biped.toml", "solo12.toml", "talos_legs.toml"):
        robot = load_robot(spec=URDF_DIR / spec)
        frames = [*robot.feet_frames, robot.chassis_frame, *(leg.hip_frame for leg in robot.legs)]
        out.append((spec, robot.model, frames))
    return out


MODELS = models()


@pytest.mark.parametrize("name, model, frames", MODELS, ids=[m[0] for m in MODELS])
@SETTINGS
@given(seed=st.integers(0, 2**31 - 1))
def test_kinematics_equal_pinocchio(name, model, frames, seed):
    record, arrays = kinematics_of(model, frames)
    q = random_configuration(model, np.random.default_rng(seed))
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    Jcom = pin.jacobianCenterOfMass(model, data, q, False)
    kinematics.placements(record, q)
    assert np.abs(arrays["J"] - data.J).max() < 1e-12, f"{name}: world joint Jacobian"
    H = np.zeros((len(frames), 4, 4))
    kinematics.frame_placements(record, len(frames), H)
    for k, f in enumerate(frames):
        assert np.abs(H[k] - data.oMf[f].homogeneous).max() < 1e-12, f"{name}: frame {model.frames[f].name}"
    com, jcom = np.zeros(3), np.zeros((3, model.nv))
    kinematics.center_of_mass(record, com, jcom)
    assert np.abs(com - data.com[0]).max() < 1e-12, f"{name}: CoM"
    assert np.abs(jcom - Jcom).max() < 1e-12, f"{name}: CoM Jacobian"
    origins, base = np.zeros((model.njoints - 2, 3)), np.zeros((4, 4))
    kinematics.joint_origins(record, origins, base)
    expected = np.array([data.oMi[j].translation for j in range(2, model.njoints)])
    assert np.abs(origins - expected).max() < 1e-12
    assert np.abs(base - data.oMi[1].homogeneous).max() < 1e-12


def lie_tables(model: pin.Model):
    record, arrays = kinematics_of(model, [])
    return arrays["kind"], arrays["iq"], arrays["iv"]


@pytest.mark.parametrize("name, model", [(m[0], m[1]) for m in MODELS], ids=[m[0] for m in MODELS])
@SETTINGS
@given(seed=st.integers(0, 2**31 - 1), scale=st.sampled_from([0.0, 1e-9, 1e-5, 0.05, 0.099, 0.101, 0.7, 2.0]))
def test_lie_group_operations_equal_pinocchio(name, model, seed, scale):
    """q (+) v, q1 (-) q0 and the transposed derivatives, at tiny to large steps (the Taylor
    series and the closed forms both). Pinocchio's own Jexp6 is off by up to ~1e-10 near
    1e-3 rad (its closed form cancels): 1e-8 leaves room for that, and is far below any
    wrong term."""
    kind, iq, iv = lie_tables(model)
    rng = np.random.default_rng(seed)
    work, work6 = np.zeros((lie.WORK, 3, 3)), np.zeros((6, 6))
    q0 = random_configuration(model, rng)
    v = scale * rng.normal(size=model.nv)
    q1 = np.zeros(model.nq)
    lie.integrate(kind, iq, iv, q0, v, q1, work)
    assert np.abs(q1 - pin.integrate(model, q0, v)).max() < 1e-12
    d = np.zeros(model.nv)
    far = random_configuration(model, rng)
    lie.difference(kind, iq, iv, q0, far, d, work)
    assert np.abs(d - pin.difference(model, q0, far)).max() < 1e-10
    lam = rng.normal(size=model.nv)
    out_q, out_v = np.zeros(model.nv), np.zeros(model.nv)
    lie.integrate_transpose(kind, iq, iv, q0, v, lam, out_q, out_v, work, work6)
    assert np.abs(out_q - pin.dIntegrate(model, q0, v, pin.ARG0).T @ lam).max() < 1e-8
    assert np.abs(out_v - pin.dIntegrate(model, q0, v, pin.ARG1).T @ lam).max() < 1e-8
    out0, out1 = np.zeros(model.nv), np.zeros(model.nv)
    lie.difference_transpose(kind, iq, iv, q0, q1, lam, out0, out1, work, work6)
    assert np.abs(out0 - pin.dDifference(model, q0, q1, pin.ARG0).T @ lam).max() < 1e-8
    assert np.abs(out1 - pin.dDifference(model, q0, q1, pin.ARG1).T @ lam).max() < 1e-8


def test_se3_right_jacobian_is_exact():
    """J_r(v) = sum_k (-ad v)^k / (k + 1)!, which converges fast for small v: the kernel's
    closed form and Taylor series agree with it to 1e-15 (Pinocchio 4.1's Jexp6 to ~1e-10)."""
    def hat(w):
        return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])

    rng = np.random.default_rng(1)
    work = np.zeros((lie.WORK, 3, 3))
    for scale in (1e-6, 1e-3, 0.05, 0.3):
        v = scale * rng.normal(size=6)
        ad = np.zeros((6, 6))
        ad[:3, :3] = ad[3:, 3:] = hat(v[3:])
        ad[:3, 3:] = hat(v[:3])
        exact, term = np.zeros((6, 6)), np.eye(6)
        for k in range(30):
            exact += term / factorial(k + 1)
            term = term @ -ad
        J, Ji = np.zeros((6, 6)), np.zeros((6, 6))
        lie.right_jacobian(v, J, work)
        lie.right_jacobian_inverse(v, Ji, work)
        assert np.abs(J - exact).max() < 1e-15, scale
        assert np.abs(Ji @ exact - np.eye(6)).max() < 1e-14, scale


@pytest.mark.parametrize("spec", ["planar_biped.toml", "solo12.toml"])
@SETTINGS
@given(seed=st.integers(0, 2**31 - 1))
def test_hessian_products_equal_task_hessian(spec, seed):
    """sum_k s_k alpha_k^T dJ/dq_i beta_k of the kernel against TaskHessian's dJ/dq."""
    robot = load_robot(spec=URDF_DIR / spec)
    rng = np.random.default_rng(seed)
    q = robot.integrate(stance(robot, tilt=0.05), 0.3 * rng.normal(size=robot.nv))
    state = compute_state(robot, q)
    D = TaskHessian(robot)(state)  # (nv, m, nv)
    record, _ = kinematics_of(robot.model, list(robot.feet_frames))
    m, nv = robot.task_size, robot.nv
    alphas, betas, scales = rng.normal(size=(3, m)), rng.normal(size=(3, nv)), rng.normal(size=3)
    out = rng.normal(size=nv)
    expected = out + sum(scales[k] * np.einsum("r,irc,c->i", alphas[k], D, betas[k]) for k in range(3))
    hessian.hessian_products(record, np.ascontiguousarray(robot.task_rows, dtype=np.int64),
                             np.ascontiguousarray(state.feet_jacobian), alphas, betas, scales, 3, out,
                             np.zeros((4, 3, 6)))
    assert np.abs(out - expected).max() < 1e-12 * max(1.0, np.abs(expected).max())


def test_unknown_joints_are_refused():
    model = pin.Model()
    root = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root")
    model.addJoint(root, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    with pytest.raises(TreeError, match="'ball' is a JointModelSpherical"):
        kinematic_tree(model, [], [])
