//! The closed-loop test bench shared by the integration tests: the true plant (the KR210 with
//! friction and armature), the controller's wrong model, the test trajectory, the gains, and
//! a 1 kHz sampled-data simulation.
//!
//! Plant drive parameters: the default robot's (`zerog_controllers::DEFAULT_ROBOT_DRIVES`, the
//! URDF has none).
//!
//! The controller's model: masses and first moments alternately +20 % and −20 % (link 1 +,
//! link 2 −, …; the centres of mass stay put), friction halved, armature missing.
//!
//! Integration: the controller's torque is held over each 1 ms period (a digital servo's
//! zero-order hold), and the plant advances by one classical RK4 step of 1 ms. The plant's
//! own dynamics are slow (gravity-pendulum and friction time scales ≳ 0.1 s, much longer than
//! 1 ms), so one RK4 step per period is exact to far below the tracking errors measured:
//! `one_rk4_step_per_period_is_converged` in closed_loop.rs checks it against 4 sub-steps.
#![allow(dead_code)]

use zerog_controllers::{
    CascadeGains, ComputedTorqueGains, ControlLaw, Controller, DEFAULT_ROBOT_DRIVES,
    FourierTrajectory, GravityMode, PdGains, Reference, SafetyConfig, SwitchingGains,
    joint_inertia_envelope, switching_gain_bound,
};
use zerog_dynamics::nalgebra::SVector;
use zerog_dynamics::simulate::{Integrator, State, step};
use zerog_dynamics::{Model, Workspace};

pub type V6 = SVector<f64, 6>;
pub type Trajectory = FourierTrajectory<f64, 6, 5>;

/// Servo period [s].
pub const PERIOD: f64 = 1e-3;
/// Length of every closed-loop run [s].
pub const DURATION: f64 = 30.0;
/// Closed-loop natural frequency of every design [rad/s] (≈ 4.8 Hz: below the first
/// structural modes of an arm this size, ~10 Hz, and 1/33 of the servo rate).
pub const BANDWIDTH: f64 = 30.0;
/// Damping ratio of every design.
pub const DAMPING: f64 = 1.0;

/// Armature of the true plant [kg m²].
pub const ARMATURE: [f64; 6] = DEFAULT_ROBOT_DRIVES.armature;
/// Coulomb friction of the true plant [N m].
pub const COULOMB: [f64; 6] = DEFAULT_ROBOT_DRIVES.coulomb;
/// Viscous friction of the true plant [N m s/rad].
pub const VISCOUS: [f64; 6] = DEFAULT_ROBOT_DRIVES.viscous;
/// Torque limits [N m] (assumed: the URDF's effort limits are unknown).
pub const TORQUE_LIMIT: [f64; 6] = DEFAULT_ROBOT_DRIVES.torque_limit;

/// The KR210 with armature, Coulomb and viscous friction on every joint (10 kg m², 50 N m,
/// 20 N m s), so that every term of the controllers' model is non-zero.
pub fn model_with_drives() -> Model<f64, 6> {
    let mut model = Model::<f64, 6>::default_robot();
    let mut p = model.parameters();
    for link in &mut p.links {
        link[10] = 10.0;
        link[11] = 50.0;
        link[12] = 20.0;
    }
    model.set_parameters(&p).unwrap();
    model
}

/// The paper's limits, eq. (12)–(14), converted to rad, rad/s, rad/s².
pub fn paper_limits() -> (V6, V6, V6) {
    let deg = |v: [f64; 6]| V6::from(v) * (core::f64::consts::PI / 180.0);
    (
        deg([153.0, 24.0, 40.0, 153.0, 90.0, 180.0]),
        deg([296.0, 240.0, 310.0, 355.0, 267.0, 500.0]),
        deg([1800.0, 1500.0, 1800.0, 1800.0, 1300.0, 3000.0]),
    )
}

/// The true plant: the KR210 with the drive parameters above.
pub fn true_plant() -> Model<f64, 6> {
    let mut model = Model::<f64, 6>::default_robot();
    let mut p = model.parameters();
    for i in 0..6 {
        p.links[i][10] = ARMATURE[i];
        p.links[i][11] = COULOMB[i];
        p.links[i][12] = VISCOUS[i];
    }
    model.set_parameters(&p).unwrap();
    model
}

/// The controller's model: masses and first moments off by ±`mass_error` (alternating, e.g.
/// 0.2 for ±20 %), friction halved, armature missing. `mass_error = 0` keeps the rigid-body
/// part exact.
pub fn estimated_model(mass_error: f64) -> Model<f64, 6> {
    let truth = true_plant();
    let mut p = truth.parameters();
    for i in 0..6 {
        let factor = if i % 2 == 0 {
            1.0 + mass_error
        } else {
            1.0 - mass_error
        };
        for k in 0..4 {
            p.links[i][k] *= factor;
        }
        p.links[i][10] = 0.0;
        p.links[i][11] *= 0.5;
        p.links[i][12] *= 0.5;
    }
    let mut model = truth.clone();
    model.set_parameters(&p).unwrap();
    model
}

/// Fundamental of the test trajectory [rad/s]. The paper's w_f = 0.05 rad/s has a 126 s
/// period (a 30 s run sees a quarter of it) and, inside q_max, velocities below 0.03 rad/s;
/// 0.5 rad/s (12.6 s period) makes 30 s cover 2.4 periods and moves the arm at up to 0.6 rad/s.
pub const FUNDAMENTAL: f64 = 0.5;

/// A 5-harmonic Fourier trajectory from rest at q = 0 (eq. 15–17 corrected: Σa = 0, Σ l b = 0),
/// scaled so its conservative peaks use 90 % of the tightest of the paper's limits and the
/// KR210's own.
pub fn test_trajectory() -> Trajectory {
    let (q_max, v_max, a_max) = paper_limits();
    let robot = Model::<f64, 6>::default_robot();
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut a = [[0.0; 5]; 6];
    let mut b = [[0.0; 5]; 6];
    for i in 0..6 {
        // Raw amplitudes growing with l, so each harmonic moves the position about equally
        // and the higher ones dominate velocity and acceleration.
        for l in 0..5 {
            a[i][l] = uniform() * (l + 1) as f64;
            b[i][l] = uniform() * (l + 1) as f64;
        }
        // Project onto Σ a_l = 0 and Σ l b_l = 0 (start at rest, eq. 16–17).
        let mean = a[i].iter().sum::<f64>() / 5.0;
        a[i].iter_mut().for_each(|x| *x -= mean);
        let lb: f64 = (0..5).map(|l| (l + 1) as f64 * b[i][l]).sum();
        let ll: f64 = (0..5).map(|l| ((l + 1) * (l + 1)) as f64).sum();
        for l in 0..5 {
            b[i][l] -= lb / ll * (l + 1) as f64;
        }
    }
    let unscaled = Trajectory::starting_at(FUNDAMENTAL, V6::zeros(), a, b).unwrap();
    let peaks = unscaled.peaks();
    for i in 0..6 {
        let limits = &robot.joint(i).limits;
        let position_room = q_max[i].min(limits.upper).min(-limits.lower);
        let velocity_room = v_max[i].min(limits.velocity.unwrap());
        let position = unscaled.offset()[i].abs() + peaks.position_amplitude[i];
        let scale = 0.9
            * (position_room / position)
                .min(velocity_room / peaks.velocity[i])
                .min(a_max[i] / peaks.acceleration[i]);
        for l in 0..5 {
            a[i][l] *= scale;
            b[i][l] *= scale;
        }
    }
    Trajectory::starting_at(FUNDAMENTAL, V6::zeros(), a, b).unwrap()
}

/// The inertia the gains are scaled by: the estimated model's largest `M̂_ii` along the
/// trajectory plus the armature from the motors' data sheets (which a commissioning engineer
/// has, even where the identified model left it out).
pub fn design_inertia(estimated: &Model<f64, 6>, trajectory: &Trajectory) -> V6 {
    joint_inertia_envelope(estimated, trajectory, 0.0, DURATION, 301).unwrap() + V6::from(ARMATURE)
}

pub fn safety() -> SafetyConfig<f64, 6> {
    SafetyConfig::with_torque_limit(V6::from(TORQUE_LIMIT))
}

/// The gains of every design on `inertia`.
pub struct Designs {
    pub pd: PdGains<f64, 6>,
    pub cascade: CascadeGains<f64, 6>,
    pub computed_torque: ComputedTorqueGains<f64, 6>,
}

pub fn designs(inertia: &V6) -> Designs {
    Designs {
        pd: PdGains::for_bandwidth(inertia, BANDWIDTH, DAMPING).unwrap(),
        // α = 0.1: a filtered acceleration feedback of a tenth of the inertia; τ_f = 2 periods.
        cascade: CascadeGains::for_bandwidth(inertia, BANDWIDTH, DAMPING, 0.1, 2.0 * PERIOD)
            .unwrap(),
        computed_torque: ComputedTorqueGains::for_bandwidth(BANDWIDTH, DAMPING).unwrap(),
    }
}

/// VS gains: Υ = 1.2 × the design-time bound of σ̄ (eq. 24–25) of `estimated` against
/// `truth`, with boundary layer factor `layer` (0: pure sign, as in the paper).
pub fn switching(
    estimated: &Model<f64, 6>,
    mode: GravityMode,
    truth: &Model<f64, 6>,
    trajectory: &Trajectory,
    inertia: &V6,
    layer: f64,
) -> SwitchingGains<f64, 6> {
    let bound =
        switching_gain_bound(estimated, mode, truth, trajectory, 0.0, DURATION, 3001).unwrap();
    SwitchingGains::for_bound(&bound.per_joint, 1.2, inertia, PERIOD, layer).unwrap()
}

/// What a closed-loop run measured.
#[derive(Clone, Debug)]
pub struct Run {
    /// `max_t |e_i(t)|` [rad].
    pub max_error: V6,
    /// `e(t)` at every step, for comparing runs sample by sample.
    pub errors: Vec<V6>,
    /// `max_t |τ_i(t)|` [N m].
    pub max_torque: V6,
    /// Steps where the safety stage clipped or faulted.
    pub abnormal_steps: usize,
}

/// Runs `controller` against `plant` for `DURATION` from rest at the trajectory's start,
/// `sub_steps` RK4 steps per servo period.
pub fn run<R: Reference<f64, 6>, L: ControlLaw<f64, 6>>(
    mut controller: Controller<f64, 6, R, L>,
    plant: &Model<f64, 6>,
    sub_steps: usize,
) -> Run {
    let start = controller.reference().sample(0.0);
    let mut state = State {
        q: start.q,
        qd: start.qd,
    };
    let mut workspace = Workspace::new();
    let steps = (DURATION / PERIOD).round() as usize;
    let mut result = Run {
        max_error: V6::zeros(),
        errors: Vec::with_capacity(steps),
        max_torque: V6::zeros(),
        abnormal_steps: 0,
    };
    let h = PERIOD / sub_steps as f64;
    for _ in 0..steps {
        let command = controller.step(PERIOD, &state.q, &state.qd);
        let error = controller.desired().q - state.q;
        result.max_error = result.max_error.sup(&error.abs());
        result.max_torque = result.max_torque.sup(&command.torque.abs());
        result.errors.push(error);
        if !command.status.is_nominal() {
            result.abnormal_steps += 1;
        }
        for _ in 0..sub_steps {
            step(
                plant,
                &mut workspace,
                &mut state,
                &command.torque,
                h,
                Integrator::RungeKutta4,
            )
            .expect("the plant's mass matrix is positive definite");
        }
    }
    result
}

pub fn fmt(v: &V6) -> String {
    v.iter()
        .map(|x| format!("{x:9.2e}"))
        .collect::<Vec<_>>()
        .join(" ")
}
