"""The native closed loop (zerog.bench.native_loop) is the Python reference loop
(zerog.bench.closed_loop.run_python_loop) in compiled code: the same run gives the same record
bit for bit (the same float64 operations in the same order: measurement, controller, limits,
delay line; MuJoCo is the same library on the same data), for every controller, both modes,
and plants of any PlantConfig; a plant whose state goes bad stops both the same way; runs in
threads at once agree with runs one after another; Ctrl-C leaves no state behind."""

import _thread
import threading
import time

import mujoco
import numpy as np
import pytest

import zerog
from zerog.bench import native_loop
from zerog.bench.closed_loop import PLANT_FAULT_KIND, run_closed_loop
from zerog.bench.gains import CONTROLLERS, DesignRule, design_gains, joint_inertia
from zerog.bench.pipeline import _controller
from zerog.mujoco import Payload, Plant, PlantConfig
from zerog.records import RunMetadata

ARRAYS = ("time", "q", "qd", "applied", "command", "feedforward", "feedback", "switching", "saturated")
ARRAYS += ("q_desired", "qd_desired", "qdd_desired")


def reference(dof, seed=3, scale=0.2):
    rng = np.random.default_rng(seed)
    a, b = rng.uniform(-1, 1, (2, dof, 3)) * scale
    a[:, 0] -= a.sum(axis=1)
    b[:, 0] -= (np.arange(1, 4) * b).sum(axis=1)
    return zerog.FourierTrajectory.starting_at(2.0, np.full(dof, 0.3), a, b)


def setup(config, name="pd_plus", mode="ground", urdf=None):
    plant = Plant(config=config) if urdf is None else Plant(urdf, config)
    model = plant.truth
    ref = reference(plant.dof)
    q_d = ref.sample(np.arange(0.0, 1.0, 1e-3))[0]
    gains = design_gains(joint_inertia(model, q_d) + plant.armature, np.full(plant.dof, 50.0), DesignRule())
    controller = _controller(name, model, ref, gains[name], mode, plant.torque_limit)
    plant.reset(q_d[0], torque=plant.truth.gravity_torque(q_d[0]) if config.gravity else None)
    return plant, controller, ref


def run_both(config, name="pd_plus", mode="ground", duration=0.6, **kw):
    runs, plants = [], []
    for loop in ("python", "native"):
        plant, controller, ref = setup(config, name, mode, **kw)
        runs.append(run_closed_loop(plant, controller, ref, duration, RunMetadata.for_model(plant.truth), loop=loop))
        plants.append(plant)
    return runs, plants


def assert_same(python, native):
    for name in ARRAYS:
        a, b = getattr(python, name), getattr(native, name)
        assert a.shape == b.shape, name
        assert np.array_equal(a, b, equal_nan=True), name
    assert python.faults == native.faults
    assert python.stopped == native.stopped or (python.stopped is not None and native.stopped is not None)


def assert_same_plant(a, b):
    for name in ("measured_q", "measured_qd", "q", "qd"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert np.array_equal(a._queue, b._queue) and a._head == b._head
    assert a.time == b.time
    assert a._noise_next == b._noise_next


@pytest.mark.parametrize("name", CONTROLLERS)
@pytest.mark.parametrize("mode", ["ground", "space"])
def test_every_controller_gives_the_same_record_both_ways(name, mode):
    config = PlantConfig(gravity=mode == "ground")
    (python, native), plants = run_both(config, name, mode)
    assert_same(python, native)
    assert_same_plant(*plants)
    assert python.stopped is None and len(python.time) == 600
    # The record has the command parts (not NaN: the law ran).
    assert np.all(np.isfinite(native.feedforward)) and np.all(np.isfinite(native.feedback))


@pytest.mark.parametrize(
    "changes",
    [
        {"delay_steps": 0},
        {"delay_steps": 4, "position_noise": 2e-5},
        {"delay_steps": 2, "encoder_counts": 2**12, "velocity_cutoff": None},
        {"encoder_counts": 0, "position_noise": 0.0, "seed": 7},
        {"payload": Payload(50.0, (0.0, 0.1, 0.2)), "frictionloss": 10.0, "armature": 1.0, "damping": 2.0},
        # Torque limits the controller hits: saturation flags and clipped torques.
        {"torque_limit": [3e3, 4e3, 2e3, 300.0, 300.0, 100.0]},
    ],
)
def test_any_plant_config_gives_the_same_record_both_ways(changes):
    (python, native), plants = run_both(PlantConfig(**changes), "computed_torque")
    assert_same(python, native)
    assert_same_plant(*plants)


def test_saturation_is_recorded_the_same_way():
    (python, native), _ = run_both(PlantConfig(torque_limit=[3e3, 4e3, 2e3, 300.0, 300.0, 100.0]), "pd_plus")
    assert python.saturated.any()
    assert np.array_equal(python.saturated, native.saturated)


def test_another_urdf_gives_the_same_record_both_ways():
    # A shorter chain of the default robot: another joint count, derived friction.
    urdf = zerog.DEFAULT_ROBOT_URDF
    model = zerog.Model.default_robot()
    plant_python = Plant(urdf, PlantConfig(), tip=model.link_names[3])
    dof = plant_python.dof
    assert dof < 6
    runs, plants = [], []
    for loop in ("python", "native"):
        plant = Plant(urdf, PlantConfig(), tip=model.link_names[3])
        ref = reference(dof)
        q0 = ref.sample(np.zeros(1))[0][0]
        controller = zerog.PdPlus(plant.truth, ref, 1e5, 1e3, torque_limit=plant.torque_limit)
        plant.reset(q0, torque=plant.truth.gravity_torque(q0))
        runs.append(run_closed_loop(plant, controller, ref, 0.3, RunMetadata.for_model(plant.truth), loop=loop))
        plants.append(plant)
    assert_same(*runs)
    assert_same_plant(*plants)


def absurd_command_run(loop):
    # No torque limit on either side and an absurd stiffness: MuJoCo refuses the torque.
    plant = Plant(config=PlantConfig(gravity=False, torque_limit=1e30))
    ref = reference(plant.dof)
    controller = zerog.PdPlus(plant.truth, ref, 1e14, 0.0, mode="space", torque_limit=np.inf)
    plant.reset(np.zeros(plant.dof))
    return run_closed_loop(plant, controller, ref, 1.0, RunMetadata.for_model(plant.truth), loop=loop), plant


def poisoned_state_run(loop):
    # A MuJoCo callback makes the state non-finite at t = 0.2 s (once): MuJoCo resets it.
    poisoned = []

    def poison(model, data):
        if data.time >= 0.2 and not poisoned:
            data.qvel[0] = np.nan
            poisoned.append(data.time)

    plant, controller, ref = setup(PlantConfig())
    mujoco.set_mjcb_control(poison)
    try:
        run = run_closed_loop(plant, controller, ref, 1.0, RunMetadata.for_model(plant.truth), loop=loop)
    finally:
        mujoco.set_mjcb_control(None)
    assert len(poisoned) == 1
    return run, plant


@pytest.mark.parametrize("make, warning", [(absurd_command_run, "warning 6"), (poisoned_state_run, "not finite")])
def test_a_plant_whose_state_goes_bad_stops_the_run_with_a_status(make, warning):
    (python, _), (native, plant) = make("python"), make("native")
    for run in (python, native):
        assert run.stopped is not None and warning in run.stopped
        assert 1 < len(run.time) < 1000
        assert run.faults[-1]["kind"] == PLANT_FAULT_KIND
        # The record of a stopped run still writes (a shorter run).
        assert len(run.to_record().joint_state.time_ns) == len(run.time)
    assert_same(python, native)
    # The plant is left usable: it steps on, finite.
    plant.step(np.zeros(plant.dof))
    assert np.all(np.isfinite(plant.q))


def test_runs_in_threads_at_once_agree_with_runs_one_after_another():
    configs = [PlantConfig(seed=1), PlantConfig(seed=2, delay_steps=3, gravity=False)]
    modes = ["ground", "space"]
    sequential = []
    for c, m in zip(configs, modes):
        plant, controller, ref = setup(c, "cascaded_pd_plus", m)
        sequential.append(run_closed_loop(plant, controller, ref, 1.5, RunMetadata.for_model(plant.truth)))
    results = [None, None]
    errors = []
    barrier = threading.Barrier(2)

    def work(i):
        try:
            plant, controller, ref = setup(configs[i], "cascaded_pd_plus", modes[i])
            barrier.wait()
            results[i] = run_closed_loop(plant, controller, ref, 1.5, RunMetadata.for_model(plant.truth))
        except BaseException as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for a, b in zip(sequential, results):
        assert_same(a, b)
    # The loop installs nothing process-global.
    assert mujoco.get_mjcb_control() is None


def test_ctrl_c_between_chunks_leaves_the_plant_and_controller_usable(monkeypatch):
    monkeypatch.setattr(native_loop, "CHUNK_STEPS", 50)
    plant, controller, ref = setup(PlantConfig())
    # Late enough that the run has started (its noise is drawn first).
    timer = threading.Timer(1.0, _thread.interrupt_main)
    timer.start()
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        # Long enough that the interrupt lands while it runs.
        run_closed_loop(plant, controller, ref, 600.0, RunMetadata.for_model(plant.truth))
    timer.cancel()
    assert time.perf_counter() - start < 60.0
    # The plant has the measurement of the steps that ran (its clock says how many).
    steps = int(round(plant.time / plant.config.timestep))
    assert 0 < steps < 600_000
    assert mujoco.get_mjcb_control() is None
    # Nothing is left held: the controller steps, and the plant runs on in either loop.
    controller.step(plant.time, plant.measured_q, plant.measured_qd)
    controller.reset()
    for loop in ("python", "native"):
        run = run_closed_loop(plant, controller, ref, 0.01, RunMetadata.for_model(plant.truth), loop=loop)
        assert run.stopped is None


def test_a_python_mujoco_callback_still_runs_inside_the_native_loop():
    calls = []

    def callback(model, data):
        calls.append(data.time)

    runs = []
    for loop in ("python", "native"):
        plant, controller, ref = setup(PlantConfig())
        mujoco.set_mjcb_control(callback)
        try:
            calls.clear()
            runs.append(run_closed_loop(plant, controller, ref, 0.1, RunMetadata.for_model(plant.truth), loop=loop))
        finally:
            mujoco.set_mjcb_control(None)
        # Once per step, and with the GIL (a Python callback needs it).
        assert len(calls) == 100
    assert_same(*runs)


def test_bad_input_is_refused_before_the_run():
    plant, controller, ref = setup(PlantConfig())

    class NotZerog:
        dof = 6

    with pytest.raises(TypeError, match="zerog controller"):
        run_closed_loop(plant, NotZerog(), ref, 0.1, RunMetadata.for_model(plant.truth))
    with pytest.raises(ValueError, match="loop"):
        run_closed_loop(plant, controller, ref, 0.1, RunMetadata.for_model(plant.truth), loop="fortran")
    with pytest.raises(ValueError, match="two servo periods"):
        run_closed_loop(plant, controller, ref, 1e-4, RunMetadata.for_model(plant.truth))
    other = zerog.PdPlus(zerog.Model.default_robot(), ref, 1.0, 1.0)
    with pytest.raises(ValueError):
        # Not the plant's MjData for this MjModel.
        zerog._native.ServoLoop(
            plant.model,
            mujoco.MjData(mujoco.MjModel.from_xml_string("<mujoco/>")),
            native_loop.mujoco_library(),
            mujoco.mj_version(),
            list(range(6)),
            1e-3,
            10,
            plant.torque_limit,
            0.0,
            0.0,
            1.0,
            np.zeros(6),
            np.zeros(6),
            np.zeros(6),
            np.zeros((2, 6)),
            0,
            None,
            [],
        )
    with pytest.raises(ValueError, match="not loaded"):
        zerog._native.ServoLoop(
            plant.model, plant.data, "/nonexistent/libmujoco.so", mujoco.mj_version(), list(range(6)), 1e-3, 10,
            plant.torque_limit, 0.0, 0.0, 1.0, np.zeros(6), np.zeros(6), np.zeros(6), np.zeros((2, 6)), 0, None, [],
        )
    del other


def test_mj_step_controls_replays_a_run_s_motion():
    """The benchmark's ceiling (tools/bench/closed_loop_speed.py) is the run's own motion:
    replaying the applied torques from the run's start reaches the run's end state exactly;
    controls of the wrong shape, bad warning indices and a model without actuators are refused."""
    plant, controller, ref = setup(PlantConfig())
    start = (plant.data.qpos.copy(), plant.data.qvel.copy())
    run = run_closed_loop(plant, controller, ref, 0.3, RunMetadata.for_model(plant.truth), loop="native")
    end = (plant.data.qpos.copy(), plant.data.qvel.copy())
    data = mujoco.MjData(plant.model)
    data.qpos[:], data.qvel[:] = start
    mujoco.mj_forward(plant.model, data)
    lib, version = native_loop.mujoco_library(), mujoco.mj_version()
    done = zerog._native.mj_step_controls(plant.model, data, lib, version, run.applied, [])
    assert done == len(run.applied) == 300
    assert np.array_equal(data.qpos, end[0]) and np.array_equal(data.qvel, end[1])
    with pytest.raises(ValueError, match=r"controls: expected shape \(n, 6\)"):
        zerog._native.mj_step_controls(plant.model, data, lib, version, run.applied[:, :5], [])
    with pytest.raises(ValueError, match="watched_warnings"):
        zerog._native.mj_step_controls(plant.model, data, lib, version, run.applied, [10**6])
    bare = mujoco.MjModel.from_xml_string("<mujoco><worldbody><body><joint/><geom size='.1'/></body></worldbody></mujoco>")
    with pytest.raises(ValueError, match="data.ctrl|at least one actuator"):
        zerog._native.mj_step_controls(bare, mujoco.MjData(bare), lib, version, np.zeros((3, 0)), [])
