//! Identification timings on the KR210 (the paper's size and more):
//!
//! 1. `pipeline`: M = 10 000 samples, 6 joints, 78 columns: W assembly (parallel), the QR
//!    compression, base parameters (column-pivoted QR on the compressed factor), OLS and %σ;
//! 2. `consistent`: the physically consistent estimate (pseudo-inertia LMIs) on those data;
//! 3. `excitation`: the optimised excitation from a fixed random feasible start (the paper's
//!    limits, 5 harmonics, w_f = 0.5 rad/s, 100 grid points);
//! 4. `tx40`: the whole real-data processing of the Stäubli TX40 log (45 000 samples at 5 kHz).
//!
//! Run: `cargo bench --bench identify` (add `-- --json` for one JSON object per line, which
//! `tools/identify_peer/side_by_side.py` reads to run the same problems in Python with
//! Pinocchio and SciPy and print the ratios).

use std::time::Instant;

use zerog::dynamics::nalgebra::SVector;
use zerog::dynamics::{ChainSelection, Model, RobotDescription, Workspace, inverse_dynamics};
use zerog::identify::{
    BaseParameterOptions, BaseParameters, CompressedEquations, ConsistentOptions, CoupledDrive,
    CsvColumns, CsvTable, DriveTerms, ExcitationLimits, ExcitationOptions, ExperimentRecord,
    IdentificationData, Motion, ParameterLayout, Processing, SplitMix64, Transmission,
    design_excitation_with_progress, faer::Col, observation_matrix, ordinary_least_squares,
    physically_consistent_estimate, process_experiment, random_feasible_coefficients,
    random_motion, structural_base_parameters,
};

const SAMPLES: usize = 10_000;
const REPEATS: usize = 11;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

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

struct Pipeline {
    total: f64,
    materialised: f64,
    assembly: f64,
    base: f64,
    ols: f64,
    rank: usize,
    equations: CompressedEquations,
}

fn pipeline(model: &Model<f64, 6>, layout: &ParameterLayout) -> Pipeline {
    let mut rng = SplitMix64::new(7);
    let [q, qd, qdd] = random_motion(model, SAMPLES, 2.0, 5.0, &mut rng);
    let mut ws = Workspace::new();
    let mut tau = vec![vec![0.0; SAMPLES]; 6];
    for k in 0..SAMPLES {
        let s = |x: &Vec<Vec<f64>>| SVector::<f64, 6>::from_fn(|i, _| x[i][k]);
        let t = inverse_dynamics(model, &mut ws, &s(&q), &s(&qd), &s(&qdd));
        for j in 0..6 {
            tau[j][k] = t[j] + 0.5 * rng.normal();
        }
    }
    let stacked: Vec<f64> = tau.iter().flatten().copied().collect();
    let rows: Vec<_> = (0..6).map(|j| j * SAMPLES..(j + 1) * SAMPLES).collect();
    let motion = Motion {
        q: &q,
        qd: &qd,
        qdd: &qdd,
    };
    let mut times = [Vec::new(), Vec::new(), Vec::new(), Vec::new()];
    let mut last = None;
    for _ in 0..REPEATS {
        // The materialised path (W in memory, then the per-joint QR), for reference.
        let t0 = Instant::now();
        let w = observation_matrix(model, layout, motion).unwrap();
        let data = IdentificationData::new(
            w,
            Col::from_fn(stacked.len(), |i| stacked[i]),
            rows.clone(),
            layout.clone(),
        )
        .unwrap();
        std::hint::black_box(CompressedEquations::new(&data));
        let t1 = Instant::now();
        // The pipeline: W assembled and compressed in one pass, base parameters, OLS, %σ.
        let equations = CompressedEquations::from_motion(model, layout, motion, &tau).unwrap();
        let combined = equations.combined(None);
        let t2 = Instant::now();
        let base = BaseParameters::new(
            combined.as_ref().subcols(0, layout.count()),
            layout,
            BaseParameterOptions::default(),
        )
        .unwrap();
        let t3 = Instant::now();
        let ols = ordinary_least_squares(&equations, &base).unwrap();
        let t4 = Instant::now();
        std::hint::black_box(&ols.relative_std_percent);
        for (v, (a, b)) in times
            .iter_mut()
            .zip([(t0, t1), (t1, t2), (t2, t3), (t3, t4)])
        {
            v.push((b - a).as_secs_f64());
        }
        last = Some((base.rank(), equations));
    }
    let (rank, equations) = last.unwrap();
    let [materialised, assembly, base, ols] = times.map(median);
    Pipeline {
        total: assembly + base + ols,
        materialised,
        assembly,
        base,
        ols,
        rank,
        equations,
    }
}

fn tx40_seconds() -> f64 {
    let dir = format!(
        "{}/crates/identify/tests/data/staubli_tx40",
        env!("CARGO_MANIFEST_DIR")
    );
    let ratios = [32.0, 32.0, 45.0, -48.0, 45.0, 32.0];
    let start = Instant::now();
    let joints: Vec<String> = (1..=6).map(|j| format!("Joint_{j}")).collect();
    let names: Vec<&str> = joints.iter().map(String::as_str).collect();
    let columns = CsvColumns {
        sample_period: Some(0.0002),
        q: joints.iter().map(|j| j.as_str().into()).collect(),
        ..Default::default()
    };
    let positions = CsvTable::read(format!("{dir}/pos_read_data.csv")).unwrap();
    let torques = CsvTable::read(format!("{dir}/curr_data.csv")).unwrap();
    let motor = ExperimentRecord::from_table(&positions, &columns)
        .unwrap()
        .with_torques(torques.select(&names).unwrap())
        .unwrap();
    let mut record = Transmission::from_ratios(&ratios)
        .unwrap()
        .with_coupling(5, 4, ratios[5])
        .unwrap()
        .to_joint_side(motor)
        .unwrap();
    let h = std::f64::consts::FRAC_PI_2;
    record
        .offset_positions(&[0.0, -h, h, 0.0, 0.0, 0.0])
        .unwrap();
    let model: Model<f64, 6> = RobotDescription::from_urdf_file(
        format!("{dir}/tx40_mdh_modified.urdf"),
        &ChainSelection::default(),
    )
    .unwrap()
    .to_model()
    .unwrap();
    let layout = ParameterLayout::new(
        6,
        DriveTerms {
            torque_offsets: true,
            coupled: vec![CoupledDrive::sum_of("m6", &[4, 5], 6)],
        },
    )
    .unwrap();
    let processing = Processing {
        position_filter: Some((4, 100.0)),
        border: 20,
        decimation: 100,
        decimation_filter_order: 8,
        velocity_threshold: Some(vec![0.0501, 0.0501, 0.0750, 0.0716, 0.0559, 0.1222]),
        ..Processing::default()
    };
    let data = process_experiment(&model, &layout, &record, &processing).unwrap();
    let equations = CompressedEquations::new(&data);
    let combined = equations.combined(None);
    let base = BaseParameters::new(
        combined.as_ref().subcols(0, layout.count()),
        &layout,
        BaseParameterOptions::default(),
    )
    .unwrap();
    std::hint::black_box(ordinary_least_squares(&equations, &base).unwrap());
    start.elapsed().as_secs_f64()
}

fn main() {
    let json = std::env::args().any(|a| a == "--json");
    let model = kr210();
    let layout = ParameterLayout::new(6, DriveTerms::none()).unwrap();

    let p = pipeline(&model, &layout);
    if json {
        println!(
            "{{\"case\":\"pipeline\",\"samples\":{SAMPLES},\"columns\":78,\"rank\":{},\"total_s\":{:.6},\"assembly_and_qr_s\":{:.6},\"base_s\":{:.6},\"ols_s\":{:.6},\"materialised_w_and_qr_s\":{:.6}}}",
            p.rank, p.total, p.assembly, p.base, p.ols, p.materialised
        );
    } else {
        println!("pipeline, KR210, M = {SAMPLES} samples, 78 columns (median of {REPEATS}):");
        println!(
            "  W assembly + QR {:8.2} ms  (streamed; W materialised first: {:.2} ms)",
            p.assembly * 1e3,
            p.materialised * 1e3
        );
        println!(
            "  base parameters {:8.2} ms  (rank {})",
            p.base * 1e3,
            p.rank
        );
        println!("  OLS + %σ        {:8.2} ms", p.ols * 1e3);
        println!(
            "  total           {:8.2} ms  (goal < 100 ms)",
            p.total * 1e3
        );
    }

    let prior = Model::<f64, 6>::default_robot();
    let times: Vec<f64> = (0..5)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(
                physically_consistent_estimate(&prior, &p.equations, &ConsistentOptions::default())
                    .unwrap(),
            );
            t.elapsed().as_secs_f64()
        })
        .collect();
    let est = physically_consistent_estimate(&prior, &p.equations, &ConsistentOptions::default())
        .unwrap();
    if json {
        println!(
            "{{\"case\":\"consistent\",\"seconds\":{:.6},\"newton_steps\":{}}}",
            median(times.clone()),
            est.newton_steps
        );
    } else {
        println!(
            "physically consistent estimate: {:.2} ms ({} Newton steps)",
            median(times) * 1e3,
            est.newton_steps
        );
    }

    let base = structural_base_parameters(&model, &layout, 300, 1, BaseParameterOptions::default())
        .unwrap();
    let limits = ExcitationLimits::paper();
    let options = ExcitationOptions {
        fundamental: 0.5,
        grid_points: 100,
        max_iterations: 150,
        ..ExcitationOptions::default()
    };
    let start = random_feasible_coefficients(&limits, &options, &mut SplitMix64::new(3)).unwrap();
    // A line per iteration on stderr, except for the JSON output.
    let mut report = |p: &zerog::identify::ExcitationProgress| {
        if !json {
            eprintln!("{p}");
        }
    };
    let design = design_excitation_with_progress(
        &model,
        &layout,
        &base,
        &limits,
        &start,
        &options,
        &mut report,
    )
    .unwrap();
    if json {
        let z: Vec<String> = start.iter().map(|v| format!("{v:.17e}")).collect();
        let independent: Vec<String> = base.independent().iter().map(usize::to_string).collect();
        let history: Vec<String> = design
            .history
            .iter()
            .map(|h| format!("[{:.4},{:.6}]", h.seconds, h.condition))
            .collect();
        println!(
            "{{\"case\":\"excitation\",\"seconds\":{:.6},\"start_condition\":{:.6},\"condition\":{:.6},\"normalised_condition\":{:.6},\"iterations\":{},\"fine_grid_violation\":{:.3e},\"fundamental\":{},\"harmonics\":{},\"grid_points\":{},\"margin\":{},\"start\":[{}],\"independent\":[{}],\"history\":[{}]}}",
            design.seconds,
            design.start_condition.0,
            design.condition.0,
            design.condition.1,
            design.history.len() - 1,
            design.fine_grid_violation,
            options.fundamental,
            options.harmonics,
            options.grid_points,
            options.margin,
            z.join(","),
            independent.join(","),
            history.join(",")
        );
    } else {
        println!(
            "excitation: cond(W1) {:.1} → {:.1} (normalised {:.1} → {:.1}) in {} iterations, {:.2} s; fine-grid violation {:.2e}",
            design.start_condition.0,
            design.condition.0,
            design.start_condition.1,
            design.condition.1,
            design.history.len() - 1,
            design.seconds,
            design.fine_grid_violation
        );
    }

    let tx40 = median((0..3).map(|_| tx40_seconds()).collect());
    if json {
        println!("{{\"case\":\"tx40\",\"seconds\":{tx40:.6}}}");
    } else {
        println!(
            "TX40 real log, CSV to OLS (45 000 samples at 5 kHz, 87 columns): {:.0} ms",
            tx40 * 1e3
        );
    }
}
