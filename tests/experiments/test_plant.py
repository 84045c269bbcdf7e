"""The dynamic plant: hold under gravity, Pinocchio's ABA, position limits, inertia sources,
and the cross-check with MuJoCo (the same arm from its URDF, the same torques)."""

import shutil
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

import singav
from singav.arms.from_urdf import build_from_urdf
from singav.baselines.registry import solvers
from singav.experiments import metrics, scenarios, simulate
from singav.experiments import plant_kernels as PK
from singav.experiments.plant import (
    LIMIT_TOL,
    DynamicPlant,
    MissingInertias,
    PlantSettings,
    _body_names,
    plant_model,
)

mujoco = pytest.importorskip("mujoco")

#: q0 of the open-loop runs: away from the joint limits of both arms
Q0 = {"ur5": np.array([0.2, -1.2, 1.5, -1.0, 0.8, 0.3]),
      "puma560": np.array([0.3, -0.8, -1.0, 0.4, 0.6, 0.2])}


@pytest.fixture(scope="module")
def ur5():
    return singav.load("ur5")


@pytest.fixture(scope="module")
def puma():
    return singav.load("puma560")


def test_zero_reference_holds_the_arm(ur5):
    """Zero velocity reference: the computed torque is the gravity torque and the arm stays."""
    q0 = Q0["ur5"]
    plant = DynamicPlant(ur5, q0, 1e-3, 1000)
    for _ in range(1000):  # 1 s
        plant.step(np.zeros(6))
    rec = plant.record()
    g = pin.computeGeneralizedGravity(plant.model, plant.data, q0)
    assert np.abs(rec.tau[0] - g).max() < 1e-10 * np.abs(g).max()
    assert np.abs(plant.q - q0).max() < 1e-10
    assert np.abs(plant.qd).max() < 1e-9
    assert not rec.saturated.any() and not rec.at_limit.any()


def test_gravity_torque_open_loop_holds_the_arm(puma):
    """Open loop, τ = g(q0) (armature and zero-mass link 1 of the AKB data): the arm stays."""
    q0 = Q0["puma560"]
    plant = DynamicPlant(puma, q0, 1e-3, 500)
    g = pin.computeGeneralizedGravity(plant.model, plant.data, q0)
    for _ in range(500):
        plant.apply_torque(g)
    assert np.abs(plant.q - q0).max() < 1e-10


@pytest.mark.parametrize("name", ["ur5", "puma560"])
def test_known_torque_gives_aba_acceleration(name, ur5, puma):
    """One substep from (q, q̇): q̇ changes by h · ABA(q, q̇, τ), q by h times the new q̇."""
    arm = ur5 if name == "ur5" else puma
    rng = np.random.default_rng(3)
    plant = DynamicPlant(arm, Q0[name], 1e-4, 1, PlantSettings(substeps=1))
    qd0 = rng.normal(0.0, 0.5, 6)
    plant.qd = qd0.copy()
    tau = rng.normal(0.0, 5.0, 6)
    a = pin.aba(plant.model, plant.model.createData(), Q0[name], qd0, tau)
    plant.apply_torque(tau)
    assert np.allclose((plant.qd - qd0) / 1e-4, a, rtol=1e-9, atol=1e-9)
    assert np.allclose(plant.q, Q0[name] + 1e-4 * plant.qd, rtol=0, atol=1e-15)
    # the same acceleration from the mass matrix (armature included) and the bias forces
    M = pin.crba(plant.model, plant.model.createData(), Q0[name])
    M = np.triu(M) + np.triu(M, 1).T
    h = pin.nonLinearEffects(plant.model, plant.model.createData(), Q0[name], qd0)
    assert np.allclose(np.linalg.solve(M, tau - h), a, rtol=1e-9, atol=1e-9)


class _Constant:
    """A solver commanding constant joint rates whatever the twist."""

    name = "constant"

    def __init__(self, arm, qd):
        self.arm, self.qd = arm, np.asarray(qd, float)

    def joint_velocity(self, q, twist):
        return self.qd.copy()


def test_joint_driven_to_its_limit_stops_there(puma):
    """Joint 5 driven at 1 rad/s towards its upper limit: it stops there, the run says so."""
    q0 = Q0["puma560"].copy()
    q0[4] = puma.q_max[4] - 0.3
    solver = _Constant(puma, [0, 0, 0, 0, 1.0, 0])
    run = simulate.closed_loop(solver, lambda t, q: np.zeros(6), q0, tf=1.0, plant="dynamic")
    rec = run.plant
    q5 = run.Q[:, 4]
    assert q5.max() <= puma.q_max[4] + 1e-9
    assert abs(q5[-1] - puma.q_max[4]) < LIMIT_TOL
    j, (t, side) = next(iter(rec.limit_hits.items()))
    # 0.3 rad at 1 rad/s (the PI loop's overshoot of the rate below 20 %)
    assert (j, side) == (4, "upper") and 0.25 < t < 1.0
    assert "joint 5 at its upper limit" in rec.describe_limits()
    m = metrics.plant_metrics(rec, run.QD, 1e-3)
    assert m["position_limit_s"] > 0.2 and m["position_limits"].startswith("joint 5")
    # the other joints held
    assert np.abs(run.Q[-1, [0, 1, 2, 3, 5]] - q0[[0, 1, 2, 3, 5]]).max() < 1e-6


def test_kinematic_plant_unchanged(ur5):
    """plant='kinematic' is the loop of before: the compiled and Python loops agree bit for
    bit and carry no plant record; the dynamic plant refuses the compiled engine."""
    sc = scenarios.get("ur5-wrist-nearmiss")
    solver = solvers(ur5, ["dls"], "paper")["dls"]
    path = sc.path()
    a = simulate.closed_loop(solver, path, sc.q0, dt=sc.dt)
    b = simulate.closed_loop(solver, path, sc.q0, dt=sc.dt, plant="kinematic", engine="python")
    assert a.plant is None and b.plant is None
    assert np.array_equal(a.Q, b.Q, equal_nan=True)
    with pytest.raises(ValueError, match="plant must be one of"):
        simulate.closed_loop(solver, path, sc.q0, plant="rigid")
    with pytest.raises(ValueError, match="compiled"):
        simulate.closed_loop(solver, path, sc.q0, plant="dynamic", engine="compiled")


def test_inertia_sources(ur5, puma):
    assert "URDF" in plant_model(ur5).source
    pm = plant_model(puma)
    assert "Armstrong" in pm.source
    assert pm.model.inertias[2].mass == pytest.approx(17.4)
    assert pm.model.armature[0] == pytest.approx(291e-6 * 62.6111 ** 2)
    assert "reconstructed" in plant_model(singav.load("paper6r")).source


def test_arm_without_inertias_refused(tmp_path, ur5, puma):
    """A generated DH URDF (placeholder solids) and a URDF without inertials: refused, naming
    the links."""
    other = tmp_path / "other6r.urdf"
    shutil.copy(puma.urdf_path, other)
    arm = build_from_urdf(other, "tool", name="other6r", announce=False)
    with pytest.raises(MissingInertias, match="link1, link2.*dynamics.json"):
        plant_model(arm)
    root = ET.parse(ur5.urdf_path).getroot()
    for link in root.iter("link"):
        for tag in ("visual", "collision", "inertial"):
            for e in link.findall(tag):
                link.remove(e)
    bare = tmp_path / "bare_ur5.urdf"
    bare.write_text(ET.tostring(root, encoding="unicode"))
    arm = build_from_urdf(bare, "tool0", name="bare_ur5", announce=False)
    with pytest.raises(MissingInertias, match="shoulder_link"):
        plant_model(arm)


# ---------------------------------------------------------------------------- MuJoCo cross-check
def _mujoco_model(arm, model):
    """MuJoCo model of ``arm`` from its URDF without visual and collision geometry; for an arm
    whose inertias come from singav/data/dynamics.json, the link inertials replaced by the
    plant's (the other links' removed: the plant's link inertia is the whole link) and the
    armature set. Semi-implicit Euler at 0.1 ms, joint limits off (the profiles stay inside).
    """
    root = ET.parse(arm.urdf_path).getroot()
    own = "dynamics.json" not in plant_model(arm).source and "URDF" in plant_model(arm).source
    links = dict(zip(_body_names(model, arm.joint_ids), arm.joint_ids, strict=True))
    for link in root.iter("link"):
        for tag in ("visual", "collision") if own else ("visual", "collision", "inertial"):
            for e in link.findall(tag):
                link.remove(e)
        if not own and link.get("name") in links:
            inertia = model.inertias[links[link.get("name")]]
            J = inertia.inertia
            ixx, iyy = float(J[0, 0]), float(J[1, 1])
            if ixx == iyy == 0.0:  # AKB's link 1 (Izz only): it turns about the fixed base
                # z axis alone, so its Ixx, Iyy play no part; MuJoCo wants a physical inertia
                assert links[link.get("name")] == arm.joint_ids[0]
                ixx = iyy = float(J[2, 2]) / 2.0
            el = ET.SubElement(link, "inertial")
            ET.SubElement(el, "origin", {"xyz": " ".join(repr(float(x)) for x in inertia.lever),
                                         "rpy": "0 0 0"})
            ET.SubElement(el, "mass", {"value": repr(max(float(inertia.mass), 1e-9))})
            ET.SubElement(el, "inertia", {"ixx": repr(ixx), "iyy": repr(iyy),
                                          "izz": repr(float(J[2, 2])), "ixy": repr(float(J[0, 1])),
                                          "iyz": repr(float(J[1, 2])), "ixz": repr(float(J[0, 2]))})
    ET.SubElement(ET.SubElement(root, "mujoco"), "compiler", {"discardvisual": "true"})
    m = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
    m.opt.timestep = 1e-4
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_EULER
    m.jnt_limited[:] = 0
    m.dof_armature[:] = model.armature
    assert [m.joint(i).name for i in range(m.njnt)] == [model.names[j] for j in arm.joint_ids]
    assert not m.dof_damping.any() and not m.dof_frictionloss.any()
    return m


#: Amplitude of the open-loop torque sines (rad/s² times M_ii(q0))
AMPLITUDE = 0.2


@pytest.mark.parametrize("name", ["ur5", "puma560"])
def test_mujoco_open_loop_torques_agree(name, ur5, puma):
    """The same open-loop torque profile for 2 s (the gravity torque at q0 plus sines of
    amplitude 0.2 M_ii(q0)): joint positions agree with MuJoCo to 1e-6 rad (both integrate
    semi-implicit Euler at 0.1 ms from exact forward dynamics; measured ~1e-11 rad)."""
    arm = ur5 if name == "ur5" else puma
    q0 = Q0[name]
    plant = DynamicPlant(arm, q0, 1e-3, 2000)
    m = _mujoco_model(arm, plant.model)
    d = mujoco.MjData(m)
    d.qpos[:] = q0
    g = pin.computeGeneralizedGravity(plant.model, plant.data, q0)
    M = pin.crba(plant.model, plant.data, q0)
    w = 2 * np.pi * np.array([0.5, 0.7, 0.9, 1.1, 1.3, 1.7])
    worst, moved = 0.0, 0.0
    for k in range(2000):
        tau = g + AMPLITUDE * np.diag(M) * np.sin(w * k * 1e-3)
        q = plant.apply_torque(tau)
        d.qfrc_applied[:] = tau
        for _ in range(10):
            mujoco.mj_step(m, d)
        worst = max(worst, float(np.abs(d.qpos - q).max()))
        moved = max(moved, float(np.abs(q - q0).max()))
    assert plant.end_stops == 0
    assert moved > 0.2  # the profile moves the arm (not a test of a standing arm)
    assert worst < 1e-6


class _MujocoPlant(DynamicPlant):
    """The same controller (torque from Pinocchio's RNEA, the same limits) on MuJoCo's
    integration of the arm."""

    def __init__(self, arm, q0, dt, n, settings=None):
        super().__init__(arm, q0, dt, n, settings)
        self.mj = _mujoco_model(arm, self.model)
        self.mjd = mujoco.MjData(self.mj)
        self.mjd.qpos[:] = q0

    def _integrate(self, tau):
        d = self.mjd
        d.qfrc_applied[:] = tau
        peak = np.zeros(len(tau))
        for _ in range(self.substeps):
            mujoco.mj_step(self.mj, d)
            np.maximum(peak, np.abs(d.qacc), out=peak)
        self.q, self.qd = d.qpos.copy(), d.qvel.copy()
        return peak


def test_mujoco_closed_loop_metrics_agree(ur5, monkeypatch):
    """sep-edr-dir on ur5-wrist-nearmiss (its wrist burst reaches the acceleration limit), on
    the dynamic plant and on MuJoCo under the same controller: the plant metrics and the
    tracking errors agree to 1 %."""
    sc = scenarios.get("ur5-wrist-nearmiss")
    solver = solvers(ur5, ["sep-edr-dir"], "paper")["sep-edr-dir"]
    a = simulate.closed_loop(solver, sc.path(), sc.q0, dt=sc.dt, plant="dynamic")
    monkeypatch.setattr(simulate, "DynamicPlant", _MujocoPlant)
    b = simulate.closed_loop(solver, sc.path(), sc.q0, dt=sc.dt, plant="dynamic")
    assert a.plant.accel_limited.any()
    assert np.nanmax(np.abs(a.Q - b.Q)) < 1e-6  # measured ~4e-16 rad
    ma = metrics.plant_metrics(a.plant, a.QD, sc.dt)
    mb = metrics.plant_metrics(b.plant, b.QD, sc.dt)
    for key in ("tau_peak_ratio", "max_qdd_peak", "actual_peak_rate", "rate_err_rms_rad_s"):
        assert mb[key] == pytest.approx(ma[key], rel=1e-2), key
    assert np.allclose(mb["tau_rms_Nm"], ma["tau_rms_Nm"], rtol=1e-2, atol=1e-3)
    ea = metrics.error_metrics(a.pos_err, a.ori_err)
    eb = metrics.error_metrics(b.pos_err, b.ori_err)
    for key, v in ea.items():
        assert eb[key] == pytest.approx(v, rel=1e-2), key
    assert a.outcome == b.outcome == "tracked"


def _akb_model():
    """Robotics Toolbox's mdl_puma560akb built directly: the modified-DH table of Armstrong,
    Khatib & Burdick 1986 (theta, d, a, alpha) with its link masses, centres of mass and
    inertias in its own link frames, and Jm G² as armature."""
    table = [(0, 0, 0, 0), (0, 0.2435, 0, -np.pi / 2), (0, -0.0934, 0.4318, 0),
             (0, 0.4331, -0.0203, np.pi / 2), (0, 0, 0, -np.pi / 2), (0, 0, 0, np.pi / 2)]
    mass = [0, 17.4, 4.8, 0.82, 0.34, 0.09]
    com = [(0, 0, 0), (0.068, 0.006, -0.016), (0, -0.070, 0.014), (0, 0, -0.019), (0, 0, 0),
           (0, 0, 0.032)]
    diag = [(0, 0, 0.35), (0.13, 0.524, 0.539), (0.066, 0.0125, 0.066), (1.8e-3, 1.8e-3, 1.3e-3),
            (0.3e-3, 0.3e-3, 0.4e-3), (0.15e-3, 0.15e-3, 0.04e-3)]
    jm = [291e-6, 409e-6, 299e-6, 35e-6, 35e-6, 35e-6]
    gear = [-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686]
    model = pin.Model()
    parent = 0
    for i, (_, d, a, alpha) in enumerate(table):
        placement = pin.SE3(pin.utils.rotate("x", alpha), np.array([a, 0.0, 0.0])) * pin.SE3(
            np.eye(3), np.array([0.0, 0.0, d]))
        parent = model.addJoint(parent, pin.JointModelRZ(), placement, f"j{i + 1}")
        model.appendBodyToJoint(parent, pin.Inertia(mass[i], np.array(com[i], float),
                                                    np.diag(diag[i])), pin.SE3.Identity())
    model.armature[:] = np.array(jm) * np.array(gear) ** 2
    return model


def test_puma_inertias_converted_to_singavs_frames(puma):
    """The PUMA 560's dynamics.json entry (in singav's frames) gives the dynamics of the AKB
    model in its own frames: gravity torques and mass matrix at the same arm pose (AKB's q =
    singav's q - (0, 0, pi, 0, 0, 0)) agree to 0.5 % of their largest entries, the geometry's
    differences (AKB's d4 = 0.4331 m against Craig's 0.4318 m) bounding the rest."""
    akb = _akb_model()
    da = akb.createData()
    plant = plant_model(puma).model
    dp = plant.createData()
    rng = np.random.default_rng(5)
    for q in puma.random_configurations(20, rng):
        qa = q - np.array([0, 0, np.pi, 0, 0, 0])
        ga = pin.computeGeneralizedGravity(akb, da, qa)
        gp = pin.computeGeneralizedGravity(plant, dp, q)
        assert np.abs(gp - ga).max() <= 5e-3 * np.abs(ga).max()
        Ma = pin.crba(akb, da, qa)
        Mp = pin.crba(plant, dp, q)
        assert np.abs(np.triu(Mp) - np.triu(Ma)).max() <= 5e-3 * np.abs(Ma).max()


@pytest.mark.parametrize("name", ["ur5", "puma560", "z1", "panda"])
def test_compiled_aba_is_pinocchios(name):
    """The compiled articulated-body algorithm gives Pinocchio's aba (armature included) to
    1e-12 of the largest acceleration, at random states of arms with x, y and z joint axes."""
    arm = singav.load(name)
    model = plant_model(arm).model
    data = model.createData()
    chain = PK.chain(model, arm.joint_ids)
    assert chain is not None
    rng = np.random.default_rng(7)
    out = np.empty(arm.n_joints)
    for _ in range(20):
        q = rng.uniform(-3, 3, arm.n_joints)
        qd = rng.normal(0, 2, arm.n_joints)
        tau = rng.normal(0, 20, arm.n_joints)
        a = pin.aba(model, data, q, qd, tau)
        PK.aba(*chain, q, qd, tau, out)
        assert np.abs(out - a).max() <= 1e-12 * max(1.0, np.abs(a).max())


def test_compiled_integration_is_the_python_one(puma):
    """The compiled substeps (end stops included) give the Python loop's run to rounding."""
    q0 = Q0["puma560"].copy()
    q0[4] = puma.q_max[4] - 0.05
    runs = []
    for engine in ("auto", "python"):
        plant = DynamicPlant(puma, q0, 1e-3, 300, PlantSettings(engine=engine))
        assert (plant._chain is not None) == (engine == "auto")
        for _ in range(300):
            plant.step(np.array([0.5, -0.3, 0.4, 0.2, 1.0, -0.5]))
        runs.append(plant)
    a, b = runs
    assert a.end_stops == b.end_stops > 0
    assert np.abs(a.q - b.q).max() < 1e-10 and np.abs(a.qd - b.qd).max() < 1e-8
    assert np.allclose(a.record().tau, b.record().tau, rtol=1e-9, atol=1e-9)
