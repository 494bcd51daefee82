"""The ZMP of a timed trajectory (redundo.physics.zmp) and its keys in a gait's run log.

Hand-computed cases on one rigid body on a planar base (x, z, pitch: Pinocchio's difference
is q1 - q0 there, so central differences are exact for motions quadratic in time):

- accelerating along x at a, its CoM at height z: p_x = x - z a / g;
- turning about y at angular acceleration alpha, its CoM still: p_x = x - I_yy alpha / (m g);
- at rest: p = the CoM projection, on any plane.

Then the contact wrench against RNEA's base rows on a free-flyer model, the finite differences
against a known motion, and a gait run's logged ZMP against the same computation from its
end-of-sample configurations, its margin in the contact soles' hull.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from redundo.errors import InputError
from redundo.gait.schedule import GaitParameters
from redundo.physics.zmp import timed_derivatives, timed_zmp, zmp_at
from redundo.scenarios import climb_step
from redundo.summary import summarise

G = 9.81
MASS, IYY = 3.0, 0.2


def planar_body(lever: float = 0.0) -> pin.Model:
    """One body of MASS kg, I_yy = IYY, on a planar base (PX, PZ, RY), its CoM *lever* m
    along the body's x from the joint."""
    model = pin.Model()
    base = pin.JointModelComposite(3)
    base.addJoint(pin.JointModelPX())
    base.addJoint(pin.JointModelPZ())
    base.addJoint(pin.JointModelRY())
    joint = model.addJoint(0, base, pin.SE3.Identity(), "base")
    inertia = pin.Inertia(MASS, np.array([lever, 0.0, 0.0]), np.diag([0.1, IYY, 0.1]))
    model.appendBodyToJoint(joint, inertia, pin.SE3.Identity())
    model.gravity.linear = np.array([0.0, 0.0, -G])
    return model


def test_linear_acceleration_by_hand():
    model = planar_body()
    dt, a, z = 0.05, 1.5, 0.8
    ts = [0.0, dt, 2 * dt]
    qs = [np.array([0.1 + 0.2 * t + 0.5 * a * t * t, z, 0.0]) for t in ts]
    middle = timed_zmp(model, qs, ts, [0.0, 0.0, 0.0])[1]
    x = 0.1 + 0.2 * dt + 0.5 * a * dt * dt
    assert middle.point == pytest.approx([x - z * a / G, 0.0], abs=1e-12)
    assert middle.offset == pytest.approx(z * a / G, abs=1e-12)
    assert middle.force == pytest.approx([MASS * a, 0.0, MASS * G], abs=1e-10)
    # on a plane 0.3 m up, the lever arm is z - 0.3
    raised = timed_zmp(model, qs, ts, [0.3, 0.3, 0.3])[1]
    assert raised.point[0] == pytest.approx(x - (z - 0.3) * a / G, abs=1e-12)


def test_angular_acceleration_by_hand():
    model = planar_body()
    dt, alpha, x = 0.04, 2.0, -0.3
    ts = [0.0, dt, 2 * dt]
    qs = [np.array([x, 0.5, 0.5 * alpha * t * t]) for t in ts]
    middle = timed_zmp(model, qs, ts, [0.0] * 3)[1]
    # the CoM is on the joint axis: it does not move; the contacts supply I_yy alpha about y
    assert middle.moment == pytest.approx([0.0, IYY * alpha, 0.0], abs=1e-10)
    assert middle.point == pytest.approx([x - IYY * alpha / (MASS * G), 0.0], abs=1e-12)


def test_rest_is_the_com_projection():
    model = planar_body(lever=0.07)
    q = np.array([0.2, 0.6, 0.4])
    zmps = timed_zmp(model, [q, q, q], [0.0, 0.1, 0.2], [0.0, 0.1, -0.2])
    com = pin.centerOfMass(model, model.createData(), q)
    for z in zmps:
        assert z.point == pytest.approx(com[:2], abs=1e-12)
        assert z.offset == pytest.approx(0.0, abs=1e-12)


def test_contact_wrench_is_rnea_base_wrench():
    """f and n_G are RNEA's base rows (the wrench the ground must give a free-flying robot),
    moved from the base frame to the CoM in world axes."""
    model = pin.buildSampleModelHumanoidRandom()
    model.gravity.linear = np.array([0.0, 0.0, -G])
    rng = np.random.default_rng(3)
    data = model.createData()
    for _ in range(4):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        v, a = rng.normal(size=model.nv), 0.3 * rng.normal(size=model.nv)
        tau = pin.rnea(model, data, q, v, a)
        pin.forwardKinematics(model, data, q)  # rnea leaves data.oMi as it was
        oMb = data.oMi[1]
        base = pin.Force(tau[:3], tau[3:6])  # in the base frame, at its origin
        world = oMb.act(base)  # world axes, at the world origin
        com = pin.centerOfMass(model, data, q)
        at_com = pin.SE3(np.eye(3), com).actInv(world)
        zmp = zmp_at(model, model.createData(), q, v, a, 0.0)
        assert zmp is not None
        assert zmp.force == pytest.approx(at_com.linear, rel=1e-9, abs=1e-9)
        assert zmp.moment == pytest.approx(at_com.angular, rel=1e-9, abs=1e-9)


def test_finite_differences_nonuniform_and_at_rest():
    model = planar_body()
    ts = [0.0, 0.1, 0.25, 0.3]
    coefficient = np.array([0.4, -0.2, 1.0])
    qs = [coefficient * t * t + np.array([0.0, 0.5, 0.0]) for t in ts]
    v, a = timed_derivatives(model, qs, ts)
    for k in (1, 2):  # the inner samples: exact for a quadratic
        assert v[k] == pytest.approx(2 * coefficient * ts[k], abs=1e-12)
        assert a[k] == pytest.approx(2 * coefficient, abs=1e-12)
    # at rest before the first: d- = 0, h- = h+ (so a = d+ / h^2, v = d+ / 2h)
    d = qs[1] - qs[0]
    assert v[0] == pytest.approx(d / 0.2, abs=1e-12)
    assert a[0] == pytest.approx(d / 0.01, abs=1e-12)
    with pytest.raises(InputError, match=r"times \[0\.0, 0\.1, 0\.1\]"):
        timed_derivatives(model, qs[:3], [0.0, 0.1, 0.1])
    with pytest.raises(InputError, match="2 plane heights for 3"):
        timed_zmp(model, qs[:3], ts[:3], [0.0, 0.0])


def test_pulling_contacts_have_no_zmp():
    model = planar_body()
    falling = zmp_at(model, model.createData(), np.array([0.0, 0.5, 0.0]), np.zeros(3),
                     np.array([0.0, -2 * G, 0.0]), 0.0)
    assert falling is None


@pytest.mark.slow  # a whole scenario run
def test_gait_log_zmp(biped):
    """A short climb-step's logged ZMP: the same as from its end-of-sample configurations, the
    same whichever steps are kept, its margin in the sample's contact soles' hull, its lowest
    value in the header and the summary."""
    gait = GaitParameters(samples_settle=2, samples_settle_end=6, samples_transfer=12, samples_swing=10)
    log = climb_step(biped, gait=gait)
    steps = log.steps
    for key in ("zmp", "zmp_margin", "zmp_offset"):
        assert key in steps[0], f"{key} missing"
    assert log["zmp"].shape == (len(steps), 2)
    first_q = {}
    for s in steps:  # sample n's end is sample n+1's first configuration
        first_q.setdefault((s["i"], s["phase"] == "final"), s["q"])
    model, dt, names = biped.model, log.header["parameters"]["dt"], biped.spec.foot_names
    data = model.createData()
    checked = 0
    for n in (5, 14, 20, 30):  # a transfer, a swing, a landing, a swing
        qs = [np.array(first_q[(i + 1, False)]) for i in (n - 1, n, n + 1)]
        row = next(s for s in steps if s["i"] == n)
        pin.framesForwardKinematics(model, data, qs[1])
        feet = {c: data.oMf[biped.feet_frames[names.index(c)]].translation for c in row["contacts"]}
        height = np.mean([p[2] for p in feet.values()])
        expected = timed_zmp(model, qs, [0.0, dt, 2 * dt], [height] * 3)[1]
        assert row["zmp"] == pytest.approx(expected.point.tolist(), abs=1e-9), f"sample {n}"
        assert row["zmp_offset"] == pytest.approx(expected.offset, abs=1e-9), f"sample {n}"
        # the margin: the signed distance to the contact soles' hull, positive inside
        soles = [(p[0], biped.spec.foot(c).sole.length / 2) for c, p in feet.items()]
        lo, hi = min(x - h for x, h in soles), max(x + h for x, h in soles)
        assert row["zmp_margin"] == pytest.approx(min(row["zmp"][0] - lo, hi - row["zmp"][0]), abs=1e-5)
        checked += 1
    assert checked == 4
    lowest = log.header["extremes"]["zmp_margin"]
    assert lowest["value"] == pytest.approx(float(log["zmp_margin"].min()), abs=1e-15)
    assert f"lowest ZMP margin in the contact soles' hull {lowest['value']:.4g} m" in summarise(log)
    # the ends come from every step run: keeping one step in 3 logs the same ZMP at those steps
    sparse = climb_step(biped, gait=gait, every=3)
    kept = np.searchsorted(log["k"], sparse["k"])
    assert np.abs(sparse["zmp"] - log["zmp"][kept]).max() <= 1e-12
    assert sparse.header["extremes"]["zmp_margin"] == lowest
