"""The plant's MuJoCo options that buy speed change nothing in the simulation: Euler (with
MuJoCo's implicit joint damping) instead of "implicitfast", and no constraint-island
discovery, step the arm exactly as the options they replace, bit for bit, on a motion where
gravity, damping, armature, friction loss (its constraints active) and the payload act."""

import copy

import mujoco
import numpy as np
import pytest

from zerog.mujoco import Payload, Plant, PlantConfig


def _steps(model, data, controls):
    states = np.empty((len(controls), model.nq + model.nv))
    for k, row in enumerate(controls):
        data.ctrl[:] = row
        mujoco.mj_step(model, data)
        states[k, : model.nq] = data.qpos
        states[k, model.nq :] = data.qvel
    return states


def _controls(plant, steps):
    # The torque that holds the start, plus a sweep large enough to move every joint through
    # the friction loss in both directions, within the torque limits.
    t = np.arange(steps)[:, None] * plant.config.timestep
    hold = plant.truth.gravity_torque(np.zeros(plant.dof))
    sweep = 0.6 * plant.torque_limit * np.sin(2 * np.pi * (0.7 + 0.3 * np.arange(plant.dof)) * t)
    return hold + sweep


@pytest.mark.parametrize("payload", [None, Payload(5.0)])
@pytest.mark.parametrize("gravity", [True, False])
def test_euler_without_islands_steps_as_implicitfast_with_islands(payload, gravity):
    plant = Plant(config=PlantConfig(gravity=gravity, payload=payload))
    m = plant.model
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_EULER
    disabled = m.opt.disableflags
    assert disabled & int(mujoco.mjtDisableBit.mjDSBL_ISLAND)
    # Euler's implicit damping is on (the flag that would turn it off is not set).
    assert not disabled & int(mujoco.mjtDisableBit.mjDSBL_EULERDAMP)
    reference = copy.deepcopy(m)
    reference.opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    reference.opt.disableflags = disabled & ~int(mujoco.mjtDisableBit.mjDSBL_ISLAND)

    controls = _controls(plant, 3000)
    fast, slow = mujoco.MjData(m), mujoco.MjData(reference)
    states = _steps(m, fast, controls)
    expected = _steps(reference, slow, controls)

    # The motion is one where everything acts: the joints move, reverse and the friction
    # loss's constraints are active.
    qvel = states[:, m.nq :]
    assert np.all(np.ptp(qvel, axis=0) > 0.1)
    assert np.all((qvel > 0).any(axis=0) & (qvel < 0).any(axis=0))
    assert fast.nefc == plant.dof
    np.testing.assert_array_equal(states, expected)
