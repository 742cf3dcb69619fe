//! Identification on simulated data of the KR210 (the embedded default robot): the structural
//! base parameters, exact recovery from noiseless plant data, and the statistical bound with
//! torque noise.

use zerog_dynamics::Model;
use zerog_identify::{
    BaseParameterOptions, DriveTerms, FourierTrajectory, IdentificationOptions, Motion,
    ParameterClass, ParameterLayout, Processing, SimulationOptions, SplitMix64, faer::Mat,
    identify, observation_matrix, prediction_errors, process_experiment, random_motion,
    simulate_experiment, structural_base_parameters,
};

/// The KR210 with armature and friction (the URDF has none), so all 13 columns per link
/// matter.
fn kr210() -> Model<f64, 6> {
    let mut model = Model::<f64, 6>::default_robot();
    let mut p = model.parameters();
    for (i, link) in p.links.iter_mut().enumerate() {
        link[10] = [3.0, 3.0, 1.5, 0.3, 0.3, 0.1][i];
        link[11] = [40.0, 50.0, 30.0, 8.0, 6.0, 4.0][i];
        link[12] = [60.0, 70.0, 40.0, 10.0, 8.0, 5.0][i];
    }
    model.set_parameters(&p).unwrap();
    model
}

fn layout() -> ParameterLayout {
    ParameterLayout::new(6, DriveTerms::none()).unwrap()
}

/// A 5-harmonic trajectory with random coefficients, well inside the joint ranges.
fn trajectory(seed: u64) -> FourierTrajectory {
    let mut rng = SplitMix64::new(seed);
    let w = 2.0 * std::f64::consts::PI / 10.0;
    let coefficient = |rng: &mut SplitMix64, l: usize| rng.uniform(-0.25, 0.25) / l as f64;
    FourierTrajectory {
        fundamental: w,
        a: (0..6)
            .map(|_| (1..=5).map(|l| coefficient(&mut rng, l)).collect())
            .collect(),
        b: (0..6)
            .map(|_| (1..=5).map(|l| coefficient(&mut rng, l)).collect())
            .collect(),
        offset: vec![0.2, -0.6, 0.7, 0.3, -0.4, 0.5],
    }
}

#[test]
fn kr210_has_52_base_parameters_36_inertial_on_any_random_sample_set() {
    let model = kr210();
    let options = BaseParameterOptions::default();
    let first = structural_base_parameters(&model, &layout(), 300, 11, options).unwrap();
    let second = structural_base_parameters(&model, &layout(), 300, 12, options).unwrap();
    assert_eq!(first.rank(), 52);
    assert_eq!(first.count_of(ParameterClass::Inertial), 36);
    assert_eq!(second.rank(), first.rank());
    assert_eq!(second.independent(), first.independent());
    // The same columns as Pinocchio + numpy choose (tests/python/test_identify_oracle.py).
    let fixture = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/kr210_base_columns.json"),
    )
    .unwrap();
    let list = &fixture[fixture.find("\"independent\"").unwrap()..];
    let expected: Vec<&str> = list[list.find('[').unwrap() + 1..list.find(']').unwrap()]
        .split(',')
        .map(|s| s.trim().trim_matches('"'))
        .collect();
    let ours: Vec<&str> = first
        .independent()
        .iter()
        .map(|&c| first.column_names()[c].as_str())
        .collect();
    assert_eq!(ours, expected);
    println!("{} base parameters:", first.rank());
    for e in first.expressions() {
        println!("  {e}");
    }
    // The regroupings agree too (they are structural: lengths of the arm).
    let (k1, k2) = (first.regrouping(), second.regrouping());
    let largest = (0..k1.nrows())
        .flat_map(|i| (0..k1.ncols()).map(move |j| (i, j)))
        .map(|(i, j)| (k1[(i, j)] - k2[(i, j)]).abs())
        .fold(0.0, f64::max);
    assert!(largest < 1e-9, "regrouping differs by {largest}");
    // Y p = W1 π* for random p, on a third sample set.
    let mut rng = SplitMix64::new(99);
    let [q, qd, qdd] = random_motion(&model, 50, 2.0, 5.0, &mut rng);
    let w = observation_matrix(
        &model,
        &layout(),
        Motion {
            q: &q,
            qd: &qd,
            qdd: &qdd,
        },
    )
    .unwrap();
    let w1 = first.base_columns(w.as_ref());
    for _ in 0..3 {
        let p: Vec<f64> = (0..78).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let pi = first.base_values(&p);
        let wp = &w * Mat::from_fn(78, 1, |i, _| p[i]);
        let w1pi = &w1 * Mat::from_fn(52, 1, |i, _| pi[i]);
        let scale = wp.norm_l2();
        assert!((&wp - &w1pi).norm_l2() < 1e-11 * scale);
    }
}

#[test]
fn noiseless_plant_data_recover_the_base_parameters() {
    let model = kr210();
    let record =
        simulate_experiment(&model, &trajectory(1), &SimulationOptions::default()).unwrap();
    let id = identify(
        &model,
        &layout(),
        &record,
        &IdentificationOptions::default(),
    )
    .unwrap();
    assert_eq!(id.base.rank(), 52);
    let truth = id.base.base_values(model.parameters().as_slice());
    // Each value to 1e-8 of the largest base parameter of its class scale: the parameters span
    // 8 decades (Izz1 ~ 1e3 kg m², small products of inertia ~1e-2), so a relative bound per
    // parameter would test rounding of the large ones in the small ones.
    let mut worst: f64 = 0.0;
    for (i, (est, tru)) in id.ols.values.iter().zip(&truth).enumerate() {
        let err = (est - tru).abs() / tru.abs().max(1.0);
        worst = worst.max(err);
        assert!(err < 1e-8, "{}: {est} vs {tru}", id.base.expressions()[i]);
    }
    println!(
        "noiseless: worst error {worst:.2e}, cond(W1) {:.1}",
        id.ols.condition_number
    );
    // Held-out trajectory: the torques are predicted to rounding.
    let held_out =
        simulate_experiment(&model, &trajectory(2), &SimulationOptions::default()).unwrap();
    let data = process_experiment(&model, &layout(), &held_out, &Processing::default()).unwrap();
    let errors = prediction_errors(&data, &id.ols.full_vector(&id.base));
    println!(
        "held-out relative errors per joint: {:?}",
        errors.joint_relative
    );
    assert!(errors.global_relative < 1e-9);
}

#[test]
fn noisy_torques_stay_within_the_least_squares_bound() {
    let model = kr210();
    let sigma = [20.0, 20.0, 10.0, 2.0, 2.0, 1.0];
    let options = SimulationOptions {
        samples: 3000,
        torque_noise: sigma.to_vec(),
        seed: 5,
        ..SimulationOptions::default()
    };
    let record = simulate_experiment(&model, &trajectory(3), &options).unwrap();
    let id = identify(
        &model,
        &layout(),
        &record,
        &IdentificationOptions::default(),
    )
    .unwrap();
    let truth = id.base.base_values(model.parameters().as_slice());
    let wls = id.wls.as_ref().unwrap();
    // With exact regressors and independent Gaussian torque noise, π̂ − π ~ N(0, Cov) with
    // Cov = (W1ᵀ Σ⁻¹ W1)⁻¹ (WLS, weights from the residuals). So each error is within 5σ
    // (two-sided probability 6e-7 each), and the squared Mahalanobis distance is χ²(52):
    // mean 52, standard deviation √104 ≈ 10.2; 52 + 6·10.2 bounds it with probability ~1e-7.
    let r = truth.len();
    let error: Vec<f64> = wls.values.iter().zip(&truth).map(|(e, t)| e - t).collect();
    for i in 0..r {
        assert!(
            error[i].abs() < 5.0 * wls.standard_deviation[i],
            "{}: error {} > 5σ = {}",
            id.base.expressions()[i],
            error[i],
            5.0 * wls.standard_deviation[i]
        );
    }
    let cov = &wls.covariance;
    let e = Mat::from_fn(r, 1, |i, _| error[i]);
    use zerog_identify::faer::linalg::solvers::Solve;
    let solved = cov
        .llt(zerog_identify::faer::Side::Lower)
        .unwrap()
        .solve(e.as_ref());
    let chi2: f64 = (0..r).map(|i| error[i] * solved[(i, 0)]).sum();
    println!(
        "noisy: χ² = {chi2:.1} for {r} parameters; joint σ estimates {:?}",
        wls.joint_weights
            .iter()
            .map(|w| 1.0 / w)
            .collect::<Vec<_>>()
    );
    assert!(chi2 < 52.0 + 6.0 * 104f64.sqrt());
    // The weights recover the noise levels: σ̂_j within 10 % (3000 samples: relative standard
    // error of a standard deviation 1/√(2·3000) ≈ 1.3 %).
    for (w, s) in wls.joint_weights.iter().zip(sigma) {
        assert!((1.0 / w / s - 1.0).abs() < 0.1, "{} vs {s}", 1.0 / w);
    }
}

#[test]
fn physically_consistent_estimate_fits_as_well_as_ols_when_the_truth_is_consistent() {
    use zerog_identify::{ConsistentOptions, physical_consistency, physically_consistent_estimate};
    let model = kr210();
    let options = SimulationOptions {
        samples: 2000,
        torque_noise: vec![20.0, 20.0, 10.0, 2.0, 2.0, 1.0],
        seed: 8,
        ..SimulationOptions::default()
    };
    let record = simulate_experiment(&model, &trajectory(4), &options).unwrap();
    let id = identify(
        &model,
        &layout(),
        &record,
        &IdentificationOptions::default(),
    )
    .unwrap();
    // Prior: the URDF without armature and friction, i.e. wrong drive parameters.
    let prior = Model::<f64, 6>::default_robot();
    let start = std::time::Instant::now();
    let est = physically_consistent_estimate(&prior, &id.equations, &ConsistentOptions::default())
        .unwrap();
    println!(
        "consistent: {} Newton steps in {:.1} ms, residual {:.6} vs OLS {:.6}, min pseudo-inertia eigenvalues {:?}",
        est.newton_steps,
        start.elapsed().as_secs_f64() * 1e3,
        est.relative_residual,
        id.ols.relative_residual,
        est.smallest_pseudo_inertia_eigenvalue
    );
    assert!(
        est.smallest_pseudo_inertia_eigenvalue
            .iter()
            .all(|e| *e >= 0.0)
    );
    let report = physical_consistency(&est.model, 10_000, 3);
    assert!(report.is_consistent(0.0), "{report:?}");
    // OLS minimises the residual over all parameters; the consistent fit is constrained and
    // pulled (λ = 1e-6) toward the prior, so it can only be worse, here by less than 0.1 %.
    assert!(est.relative_residual >= id.ols.relative_residual * (1.0 - 1e-9));
    assert!(est.relative_residual <= id.ols.relative_residual * 1.001);
    // Its base parameters are those of the truth, within the OLS error bound (5σ).
    let truth = id.base.base_values(model.parameters().as_slice());
    let ours = id.base.base_values(&est.parameters);
    for i in 0..truth.len() {
        assert!(
            (ours[i] - truth[i]).abs() < 5.0 * id.ols.standard_deviation[i],
            "{}: {} vs {}",
            id.base.expressions()[i],
            ours[i],
            truth[i]
        );
    }
}
