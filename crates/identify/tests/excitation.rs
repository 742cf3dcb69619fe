//! Optimised excitation on the KR210 with the paper's limits (equations 12–17).

use zerog_dynamics::Model;
use zerog_identify::{
    BaseParameterOptions, BaseParameters, Derivative, DriveTerms, ExcitationLimits,
    ExcitationOptions, ParameterLayout, SplitMix64, design_excitation,
    design_excitation_with_progress, limit_violation, random_feasible_coefficients,
    structural_base_parameters,
};

/// The paper's design problem on the KR210: its model, parameter layout and base, the paper's
/// limits, 5 harmonics at 0.5 rad/s on 100 grid points, `max_iterations` SCP iterations.
struct Kr210Problem {
    model: Model<f64, 6>,
    layout: ParameterLayout,
    base: BaseParameters,
    limits: ExcitationLimits,
    options: ExcitationOptions,
}

fn kr210_problem(max_iterations: usize) -> Kr210Problem {
    let model = Model::<f64, 6>::default_robot();
    let layout = ParameterLayout::new(6, DriveTerms::none()).unwrap();
    let base = structural_base_parameters(&model, &layout, 300, 1, BaseParameterOptions::default())
        .unwrap();
    Kr210Problem {
        model,
        layout,
        base,
        limits: ExcitationLimits::paper(),
        options: ExcitationOptions {
            fundamental: 0.5,
            grid_points: 100,
            max_iterations,
            ..ExcitationOptions::default()
        },
    }
}

#[test]
fn optimised_kr210_excitation_is_far_better_conditioned_than_random_and_feasible() {
    let Kr210Problem {
        model,
        layout,
        base,
        limits,
        options,
    } = kr210_problem(25);
    let mut rng = SplitMix64::new(3);
    let start = random_feasible_coefficients(&limits, &options, &mut rng).unwrap();
    let design = design_excitation_with_progress(
        &model,
        &layout,
        &base,
        &limits,
        &start,
        &options,
        &mut |p| println!("{p}"),
    )
    .unwrap();
    // Other random feasible starts, for comparison.
    let random: Vec<f64> = (0..5)
        .map(|_| {
            let z = random_feasible_coefficients(&limits, &options, &mut rng).unwrap();
            let o = ExcitationOptions {
                max_iterations: 0,
                ..options.clone()
            };
            design_excitation(&model, &layout, &base, &limits, &z, &o)
                .unwrap()
                .condition
                .0
        })
        .collect();
    println!(
        "excitation: cond {:.1} (normalised {:.1}) from {:.1} (normalised {:.1}) in {} iterations, {:.2} s; random feasible starts: {random:.1?}; fine-grid violation {:.2e}",
        design.condition.0,
        design.condition.1,
        design.start_condition.0,
        design.start_condition.1,
        design.history.len() - 1,
        design.seconds,
        design.fine_grid_violation
    );
    let best_random = random.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(design.condition.0 < 0.2 * best_random.min(design.start_condition.0));
    // Limits hold on a grid ten times finer than the one optimised on.
    assert!(design.fine_grid_violation <= 0.0);
    assert!(limit_violation(&design.trajectory, &limits, 5000) <= 0.0);
    // Boundary conditions (15)–(17).
    let t = &design.trajectory;
    for (d, target) in [
        (Derivative::Position, limits.start.clone()),
        (Derivative::Velocity, vec![0.0; 6]),
        (Derivative::Acceleration, vec![0.0; 6]),
    ] {
        for (v, w) in t.evaluate(0.0, d).iter().zip(&target) {
            assert!((v - w).abs() < 1e-12, "{d:?}: {v} vs {w}");
        }
    }
}

#[test]
fn a_callback_that_breaks_stops_the_design_at_that_iteration() {
    use std::ops::ControlFlow;
    let Kr210Problem {
        model,
        layout,
        base,
        limits,
        options,
    } = kr210_problem(50);
    let start = random_feasible_coefficients(&limits, &options, &mut SplitMix64::new(3)).unwrap();
    let mut calls = 0;
    let design = zerog_identify::design_excitation_with_control(
        &model,
        &layout,
        &base,
        &limits,
        &start,
        &options,
        &mut |p| {
            calls += 1;
            if p.iteration == 3 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        },
    )
    .unwrap();
    assert!(design.stopped_by_caller);
    assert_eq!(calls, 4);
    assert_eq!(design.history.last().unwrap().iteration, 3);
    // The result is the last accepted iterate, within the limits, no worse than the start.
    assert!(design.fine_grid_violation <= 0.0);
    assert!(design.condition.0 <= design.start_condition.0);
    let full = design_excitation(&model, &layout, &base, &limits, &start, &options).unwrap();
    assert!(!full.stopped_by_caller);
}
