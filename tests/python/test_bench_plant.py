"""The bench's MuJoCo plant is what it claims: its rigid-body dynamics are the URDF's (with
the payload), its armature and viscous friction are those its `truth` model says, gravity
off means no gravity torque, the delay is one step, and the encoder quantises as set."""

import math

import mujoco
import numpy as np
import pytest

import zerog
from zerog.mujoco import Payload, Plant, PlantConfig

# As in test_pybind_mujoco.py: two float64 recursions agree to ~1e-14; 1e-9 shows any
# modelling difference (a frame, an inertia, an armature) while leaving rounding room.
TOL = 1e-9


def mujoco_inverse(plant, q, qd, qdd):
    d = plant.data
    d.qpos[plant._qpos] = q
    d.qvel[plant._qvel] = qd
    d.qacc[plant._qvel] = qdd
    mujoco.mj_inverse(plant.model, d)
    return d.qfrc_inverse[plant._qvel].copy()


@pytest.mark.parametrize("gravity", [True, False])
def test_without_friction_or_noise_mujoco_and_zerog_agree(gravity):
    config = PlantConfig(gravity=gravity, payload=Payload(40.0, (0.05, 0.0, 0.2)), torque_limit=1e9).ideal()
    # Armature and viscous friction stay: both sides model them the same way.
    config = PlantConfig(**{**config.__dict__, "armature": [30, 30, 10, 2, 2, 0.5], "damping": [50, 40, 30, 5, 5, 1]})
    plant = Plant(config=config)
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(30):
        q, qd, qdd = rng.uniform(-1.5, 1.5, (3, plant.dof))
        expected = mujoco_inverse(plant, q, qd, qdd)
        got = plant.truth.inverse_dynamics(q, qd, qdd)
        worst = max(worst, np.linalg.norm(got - expected) / np.linalg.norm(expected))
    assert worst < TOL
    # The payload is in the truth: 40 kg more than the URDF's arm.
    arm = zerog.Model.default_robot()
    mass = lambda m: m.parameters.reshape(m.dof, 13)[:, 0].sum()
    assert math.isclose(mass(plant.truth), mass(arm) + 40.0, rel_tol=1e-12)


def test_gravity_off_means_no_gravity_torque():
    plant = Plant(config=PlantConfig(gravity=False))
    q = np.random.default_rng(2).uniform(-1, 1, (10, plant.dof))
    assert np.all(plant.truth.gravity_torque(q) == 0.0)
    for qk in q:
        assert np.all(mujoco_inverse(plant, qk, np.zeros(plant.dof), np.zeros(plant.dof)) == 0.0)
    assert np.all(plant.model.opt.gravity == 0.0)


def test_the_delay_is_one_step():
    ideal = PlantConfig(torque_limit=1e9).ideal()
    delayed = Plant(config=PlantConfig(**{**ideal.__dict__, "delay_steps": 1}))
    direct = Plant(config=ideal)
    pulse = np.full(delayed.dof, 500.0)
    zero = np.zeros(delayed.dof)
    # step() returns the plant's own buffer: copied before the next step overwrites it.
    applied = [delayed.step(pulse).copy(), delayed.step(zero).copy()]
    direct_applied = [direct.step(zero).copy(), direct.step(pulse).copy()]
    np.testing.assert_array_equal(applied[0], zero)
    np.testing.assert_array_equal(applied[1], pulse)
    np.testing.assert_array_equal(delayed.q, direct.q)  # the same torque sequence acted
    np.testing.assert_array_equal(direct_applied[1], pulse)


def test_quantisation_and_velocity_are_what_was_set():
    counts = 4096
    config = PlantConfig(encoder_counts=counts, position_noise=0.0, velocity_cutoff=None, torque_limit=1e9)
    plant = Plant(config=config)
    quantum = 2 * math.pi / counts
    assert plant.quantum == quantum
    previous, _ = plant.measure()
    for _ in range(200):
        plant.step(np.full(plant.dof, 300.0))
        q, qd = plant.measure()
        counts_read = q / quantum
        np.testing.assert_allclose(counts_read, np.round(counts_read), atol=1e-9)
        assert np.all(np.abs(q - plant.q) <= quantum / 2 + 1e-15)
        # The drive's velocity: the backward difference of the encoder (no low-pass here).
        np.testing.assert_allclose(qd, (q - previous) / config.timestep, rtol=1e-12)
        previous = q


def test_the_drive_velocity_is_a_first_order_low_pass_of_the_encoder_difference():
    cutoff = 250.0
    config = PlantConfig(encoder_counts=0, position_noise=0.0, velocity_cutoff=cutoff, torque_limit=1e9)
    plant = Plant(config=config)
    alpha = 1 - math.exp(-2 * math.pi * cutoff * config.timestep)
    previous, filtered = plant.measure()
    for _ in range(100):
        plant.step(np.full(plant.dof, 300.0))
        q, qd = plant.measure()
        expected = (1 - alpha) * filtered + alpha * (q - previous) / config.timestep
        np.testing.assert_allclose(qd, expected, rtol=1e-12, atol=1e-15)
        previous, filtered = q, qd
    assert np.any(np.abs(qd) > 1e-3)  # the arm moved: the recursion was exercised


def test_noise_has_the_set_size():
    config = PlantConfig(encoder_counts=0, position_noise=1e-3, torque_limit=1e9, seed=5)
    plant = Plant(config=config)
    errors = []
    for _ in range(2000):
        plant.step(np.zeros(plant.dof))
        errors.append(plant.measure()[0] - plant.q)
    # 12 000 samples: the standard deviation's estimate is within 3 % at 2 sigma.
    assert abs(np.std(errors) / 1e-3 - 1) < 0.03


def test_friction_armature_and_limits_reach_mujoco():
    config = PlantConfig(damping=7.0, frictionloss=[1, 2, 3, 4, 5, 6], armature=0.5, torque_limit=[100] * 6)
    plant = Plant(config=config)
    np.testing.assert_array_equal(plant.model.dof_damping, 7.0)
    np.testing.assert_array_equal(plant.model.dof_frictionloss, [1, 2, 3, 4, 5, 6])
    np.testing.assert_array_equal(plant.model.dof_armature, 0.5)
    np.testing.assert_array_equal(plant.model.actuator_ctrlrange, [[-100, 100]] * 6)
    applied = plant.step(np.array([500, -500, 50, 0, 0, 0.0]))
    applied = plant.step(np.zeros(6))  # the first command comes out of the delay line now
    np.testing.assert_array_equal(applied, [100, -100, 50, 0, 0, 0])
    # The truth model carries the same friction and armature.
    p = plant.truth.parameters.reshape(6, 13)
    np.testing.assert_array_equal(p[:, 10], 0.5)
    np.testing.assert_array_equal(p[:, 11], [1, 2, 3, 4, 5, 6])
    np.testing.assert_array_equal(p[:, 12], 7.0)


@pytest.mark.parametrize(
    "config, words",
    [
        (PlantConfig(timestep=0.0), "timestep"),
        (PlantConfig(delay_steps=-1), "delay_steps"),
        (PlantConfig(damping=-1.0), "damping"),
        (PlantConfig(position_noise=float("nan")), "position_noise"),
    ],
)
def test_bad_plant_configuration_is_refused(config, words):
    with pytest.raises(ValueError, match=words):
        Plant(config=config)
