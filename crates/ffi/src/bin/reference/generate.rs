//! Makes the stored sequence: the KR210 tracking a Fourier trajectory under the VS controller,
//! simulated in f64 on a plant whose parameters differ from the controller's model (so the
//! feedback and switching terms work), with measurement noise, an initial error (so the
//! saturation and rate limits act), a jittered period, a NaN measurement, a zero period and
//! resets after each. Run once; the result is committed as data.

use zerog_controllers::{
    CascadeGains, ComputedTorqueGains, Controller, FaultTorque, FourierTrajectory, GravityMode,
    PdGains, Reference, SafetyConfig, SwitchingGains, VariableStructureLaw,
};
use zerog_dynamics::nalgebra::SVector;
use zerog_dynamics::simulate::{Integrator, State, step};
use zerog_dynamics::{Model, Workspace};

use crate::sequence::{DOF, EVENT_NAN_POSITION, EVENT_RESET, H, Sequence};

const STEPS: usize = 128;
const PERIOD: f64 = 1e-3;

/// xorshift64*: reproducible and dependency-free.
struct Random(u64);

impl Random {
    fn uniform(&mut self, low: f64, high: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        low + (high - low) * bits as f64 / (1u64 << 53) as f64
    }
}

/// Rounds to the nearest f32 and back: every stored value is exactly an f32.
fn r(x: f64) -> f64 {
    x as f32 as f64
}

fn stored(v: impl IntoIterator<Item = f64>) -> Vec<f32> {
    v.into_iter().map(|x| x as f32).collect()
}

pub fn generate() -> Result<Sequence, String> {
    let fail = |what: &str, e: &dyn std::fmt::Debug| format!("{what}: {e:?}");
    let mut random = Random(0x5eed_2e70_9f1f_0001);

    // The controller's model: the URDF's bodies plus the default robot's armature and an
    // estimate of its friction below the table's (a commissioning estimate is off; the plant
    // below adds 20 % to the estimate).
    let armature = zerog_controllers::DEFAULT_ROBOT_DRIVES.armature;
    let coulomb = [250.0, 250.0, 120.0, 20.0, 20.0, 8.0];
    let viscous = [180.0, 180.0, 90.0, 12.0, 12.0, 4.0];
    let urdf = zerog_ffi::generated_model::<f64>().map_err(|e| fail("generated model", &e))?;
    let mut parameters = urdf.parameters();
    for (i, link) in parameters.links.iter_mut().enumerate() {
        link[10] = armature[i];
        link[11] = coulomb[i];
        link[12] = viscous[i];
        for p in link.iter_mut() {
            *p = r(*p);
        }
    }
    let gravity = urdf.gravity().map(r);
    let flat: [f64; crate::sequence::PARAMETERS] =
        core::array::from_fn(|i| parameters.as_slice()[i]);
    let model = zerog_ffi::model_with_parameters(&flat, &[gravity.x, gravity.y, gravity.z])
        .map_err(|e| fail("model", &e))?;

    // The plant: 10 % heavier links (the estimate is off), 20 % more friction.
    let mut plant_parameters = parameters;
    for link in plant_parameters.links.iter_mut() {
        for p in link[..10].iter_mut() {
            *p *= 1.1;
        }
        link[11] *= 1.2;
        link[12] *= 1.2;
    }
    let mut plant: Model<f64, DOF> = model.clone();
    plant
        .set_parameters(&plant_parameters)
        .map_err(|e| fail("plant", &e))?;

    // The reference: 5 harmonics at 0.5 Hz, velocity amplitudes up to 0.3 rad/s.
    let fundamental = r(std::f64::consts::PI);
    let (mut a, mut b) = ([[0.0; H]; DOF], [[0.0; H]; DOF]);
    for i in 0..DOF {
        for l in 0..H {
            let scale = 0.3 / (l + 1) as f64;
            a[i][l] = r(random.uniform(-scale, scale));
            b[i][l] = r(random.uniform(-scale, scale));
        }
    }
    let offset = SVector::<f64, DOF>::from([0.1, -0.6, 0.4, 0.2, -0.3, 0.5]).map(r);
    let reference =
        FourierTrajectory::new(fundamental, offset, a, b).map_err(|e| fail("reference", &e))?;

    // Gains for ω = 30 rad/s, ζ = 1 on each joint's largest inertia along such motions
    // (the controllers crate's design, its lib.rs table).
    let inertia = SVector::<f64, DOF>::from([2080.0, 3090.0, 646.0, 14.7, 13.0, 3.03]);
    let pd = PdGains::for_bandwidth(&inertia, 30.0, 1.0).map_err(|e| fail("pd", &e))?;
    let bound = SVector::<f64, DOF>::from([741.0, 390.0, 276.0, 66.5, 55.2, 36.2]);
    let switching = SwitchingGains::for_bound(&bound, 1.2, &inertia, PERIOD, 3.0)
        .map_err(|e| fail("switching", &e))?;
    let cascade = CascadeGains::for_bandwidth(&inertia, 30.0, 1.0, 0.1, 2e-3)
        .map_err(|e| fail("cascade", &e))?;
    let ct = ComputedTorqueGains::<f64, DOF>::for_bandwidth(30.0, 1.0)
        .map_err(|e| fail("computed torque", &e))?;
    let rounded = |v: &SVector<f64, DOF>| v.map(r);
    let pd = PdGains {
        kp: rounded(&pd.kp),
        kd: rounded(&pd.kd),
    };
    let switching = SwitchingGains {
        upsilon: rounded(&switching.upsilon),
        boundary_layer: rounded(&switching.boundary_layer),
    };
    // Limits that the initial error exceeds on joint 1 for a few steps; the rate limit acts on
    // the transient.
    let torque_limit = SVector::<f64, DOF>::from([15000.0, 25000.0, 12000.0, 1000.0, 800.0, 400.0]);
    let torque_rate_limit = SVector::<f64, DOF>::from([3e6, 3e6, 1e6, 1e5, 1e5, 5e4]);
    let safety = SafetyConfig {
        torque_limit,
        torque_rate_limit: Some(torque_rate_limit),
        fault_torque: FaultTorque::HoldLast,
    };
    let law = VariableStructureLaw::new(pd, switching).map_err(|e| fail("law", &e))?;
    let mut controller = Controller::new(&model, GravityMode::Ground, reference, law, &safety)
        .map_err(|e| fail("controller", &e))?;

    let start = reference.sample(0.0);
    let error = SVector::<f64, DOF>::from([0.01, -0.008, 0.006, 0.02, -0.015, 0.02]);
    let mut state = State {
        q: start.q + error,
        qd: SVector::zeros(),
    };
    let mut ws = Workspace::new();
    let mut seq = Sequence {
        parameters: stored(parameters.as_slice().iter().copied()),
        gravity: stored(gravity.iter().copied()),
        fundamental: fundamental as f32,
        offset: stored(offset.iter().copied()),
        fourier_a: stored(a.iter().flatten().copied()),
        fourier_b: stored(b.iter().flatten().copied()),
        kp: stored(pd.kp.iter().copied()),
        kd: stored(pd.kd.iter().copied()),
        upsilon: stored(switching.upsilon.iter().copied()),
        boundary_layer: stored(switching.boundary_layer.iter().copied()),
        position_kp: stored(cascade.position_kp.iter().copied()),
        position_kd: stored(cascade.position_kd.iter().copied()),
        velocity_kp: stored(cascade.velocity_kp.iter().copied()),
        velocity_kd: stored(cascade.velocity_kd.iter().copied()),
        derivative_filter_time: cascade.derivative_filter_time as f32,
        ct_kp: stored(ct.kp.iter().copied()),
        ct_kd: stored(ct.kd.iter().copied()),
        torque_limit: stored(torque_limit.iter().copied()),
        torque_rate_limit: stored(torque_rate_limit.iter().copied()),
        ..Sequence::default()
    };
    for k in 0..STEPS {
        let event = match k {
            80 => EVENT_NAN_POSITION,
            81 | 101 => EVENT_RESET,
            _ => 0,
        };
        let period = if k == 100 {
            0.0 // a stalled timer: the controller must fault
        } else {
            r(PERIOD * (1.0 + 0.05 * random.uniform(-1.0, 1.0)))
        };
        let noise_q = SVector::<f64, DOF>::from_fn(|_, _| random.uniform(-2e-5, 2e-5));
        let noise_qd = SVector::<f64, DOF>::from_fn(|_, _| random.uniform(-2e-3, 2e-3));
        let q = (state.q + noise_q).map(r);
        let qd = (state.qd + noise_qd).map(r);
        if event == EVENT_RESET {
            controller.reset();
        }
        let mut measured = q;
        if event == EVENT_NAN_POSITION {
            measured[0] = f64::NAN;
        }
        let torque = controller.step(period, &measured, &qd).torque;
        seq.period.push(period as f32);
        seq.event.push(event);
        seq.q.extend(q.iter().map(|x| *x as f32));
        seq.qd.extend(qd.iter().map(|x| *x as f32));
        if period > 0.0 {
            step(
                &plant,
                &mut ws,
                &mut state,
                &torque,
                period,
                Integrator::RungeKutta4,
            )
            .map_err(|e| fail("plant step", &e))?;
        }
    }
    Ok(seq)
}
