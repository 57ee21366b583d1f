"""quadsim's dynamics against Pinocchio's, through the URDF export.

Pinocchio (Carpentier et al., 2019) is an independent implementation of the same rigid-body
algorithms. Loading quadsim's URDF with a free-flyer root must give the same mass matrix and the
same forward dynamics at random states, to rounding.
"""

import numpy as np
import pinocchio as pin
import pytest

import quadsim

RIGID = '[vehicle]\nblade_structure = { type = "rigid" }\n'


def pin_model(model: quadsim.Model) -> pin.Model:
    return pin.buildModelFromXML(model.urdf(), pin.JointModelFreeFlyer())


def to_pin(model: quadsim.Model, pm: pin.Model, q, v, tau):
    """Maps quadsim's state and forces to Pinocchio's conventions.

    Free joint: quadsim q = [x y z qw qx qy qz], v = [w; v] body axes; Pinocchio
    q = [x y z qx qy qz qw], v = [v; w] local. Continuous joints: Pinocchio stores (cos, sin).
    """
    pq, pv, ptau = np.zeros(pm.nq), np.zeros(pm.nv), np.zeros(pm.nv)
    vmap = np.zeros(model.nv, dtype=int)
    for name, kind, iq, iv in model.joints():
        jid = pm.getJointId("root_joint" if kind == "free" else name)
        assert jid < pm.njoints, name
        jq, jv = pm.joints[jid].idx_q, pm.joints[jid].idx_v
        if kind == "free":
            pq[jq : jq + 3] = q[iq : iq + 3]
            pq[jq + 3 : jq + 6] = q[iq + 4 : iq + 7]
            pq[jq + 6] = q[iq + 3]
            order = [3, 4, 5, 0, 1, 2]  # pin index k holds quadsim component order[k]
            for k in range(6):
                vmap[iv + order[k]] = jv + k
        else:
            if pm.joints[jid].nq == 2:
                pq[jq : jq + 2] = [np.cos(q[iq]), np.sin(q[iq])]
            else:
                pq[jq] = q[iq]
            vmap[iv] = jv
    pv[vmap] = v
    ptau[vmap] = tau
    return pq, pv, ptau, vmap


def random_state(model: quadsim.Model, rng, speed):
    q = model.neutral_configuration()
    for _, kind, iq, _ in model.joints():
        if kind == "free":
            q[iq : iq + 3] = rng.uniform(-1, 1, 3)
            quat = rng.normal(size=4)
            q[iq + 3 : iq + 7] = quat / np.linalg.norm(quat)
        else:
            q[iq] = rng.uniform(-3, 3)
    v = rng.uniform(-speed, speed, model.nv)
    tau = rng.uniform(-0.01, 0.01, model.nv)
    return q, v, tau


@pytest.mark.parametrize("toml", [None, RIGID], ids=["elastic-26dof", "rigid-10dof"])
def test_mass_matrix_and_forward_dynamics_match_pinocchio(toml):
    model = quadsim.Model(toml)
    pm = pin_model(model)
    pd = pm.createData()
    assert pm.nv == model.nv
    assert sum(i.mass for i in pm.inertias) == pytest.approx(model.total_mass, rel=1e-12)
    rng = np.random.default_rng(42)
    for _ in range(10):
        q, v, tau = random_state(model, rng, speed=5.0)
        qdd, tau_total = model.forward_dynamics(q, v, tau)
        pq, pv, ptau, vmap = to_pin(model, pm, q, v, tau_total)
        # Mass matrix (Pinocchio fills the upper triangle).
        h_pin = pin.crba(pm, pd, pq)
        h_pin = np.triu(h_pin) + np.triu(h_pin, 1).T
        h = model.mass_matrix(q)
        np.testing.assert_allclose(h_pin[np.ix_(vmap, vmap)], h, rtol=0, atol=1e-12 * np.abs(h).max())
        # Forward dynamics with the same total generalised forces (springs and dampers included,
        # which Pinocchio's URDF reader does not model).
        a_pin = pin.aba(pm, pd, pq, pv, ptau)
        err = np.linalg.norm(a_pin[vmap] - qdd) / np.linalg.norm(qdd)
        assert err < 1e-10, err


def test_a_model_reused_call_after_call_gives_what_a_fresh_one_gives():
    """A Model keeps its algorithms' scratch between calls: interleaved calls at other states,
    the mass matrix among them, leave every result bit for bit what a fresh Model returns."""
    model = quadsim.Model()
    rng = np.random.default_rng(7)
    states = [random_state(model, rng, speed=3.0) for _ in range(3)]
    for q, v, tau in states + states[::-1]:
        model.mass_matrix(states[0][0])
        qdd, tau_total = model.forward_dynamics(q, v, tau)
        fresh = quadsim.Model()
        qdd_fresh, tau_fresh = fresh.forward_dynamics(q, v, tau)
        assert qdd.tobytes() == qdd_fresh.tobytes()
        assert tau_total.tobytes() == tau_fresh.tobytes()
        assert model.mass_matrix(q).tobytes() == fresh.mass_matrix(q).tobytes()


def test_motor_inputs_are_spin_joint_torques():
    """A motor's action-reaction moment between structure and rotor about the spin axis is, in
    joint space, exactly a torque on the rotor's spin joint."""
    model = quadsim.Model()
    rng = np.random.default_rng(1)
    q, v, tau = random_state(model, rng, speed=3.0)
    u = np.array([0.05, -0.02, 0.03, 0.01])
    qdd_inputs, _ = model.forward_dynamics(q, v, tau, u)
    tau2 = tau.copy()
    for i, (name, _, _, iv) in enumerate(j for j in model.joints() if j[0].endswith("_spin")):
        assert name == f"rotor{i + 1}_spin"
        tau2[iv] += u[i]
    qdd_tau, _ = model.forward_dynamics(q, v, tau2)
    np.testing.assert_allclose(qdd_inputs, qdd_tau, rtol=1e-12, atol=1e-12 * np.abs(qdd_tau).max())


def test_bad_inputs_raise_errors_that_say_what_is_wrong():
    model = quadsim.Model()
    with pytest.raises(quadsim.DimensionError, match=r"q must be a 1-D array of 27 float64.*got shape \(3,\)"):
        model.forward_dynamics(np.zeros(3), np.zeros(model.nv))
    with pytest.raises(quadsim.InvalidValueError, match="quaternion"):
        model.forward_dynamics(np.zeros(model.nq), np.zeros(model.nv))
    with pytest.raises(quadsim.ScenarioError, match="unknown field `blade_colour`"):
        quadsim.Model("[vehicle]\nblade_colour = 1\n")
    with pytest.raises(quadsim.ScenarioError, match="vehicle.blade_chord"):
        quadsim.Model("[vehicle]\nblade_chord = -0.02\n")
