//! The paper's central claim: a ground test with gravity compensation stands in for a space
//! robot without it. Ground: the true plant under gravity with the controller in ground mode.
//! Space: the same plant with gravity zero, the controller in space mode (eq. 37). Same
//! trajectory, same gains, same (wrong) inertial and friction model.
//!
//! With an exact gravity model the two closed loops differ only by `G(q) − Ĝ(q_d) ≈ ∂G/∂q·e`,
//! a change of the loop stiffness by `‖∂G/∂q‖ / K_P` (≈ 12 kN m/rad against 2.8 MN m/rad on
//! joint 2: 0.4 %). So the claim holds to about that: the bound asserted is
//! `max_t |e_ground(t) − e_space(t)| ≤ 1 % of max_t |e_space(t)|` on every joint, for every
//! continuous law. VS with a pure sign is discontinuous: the tiny difference changes its
//! switching sequence, and the two runs differ sample by sample by up to a third of the error
//! while their maximum errors agree within 3 % (asserted).
//!
//! Where it breaks: a wrong gravity model. The ground loop then carries the extra disturbance
//! `G̃ = Ĝ − G`, which the space loop never sees, and the ground error overstates the space
//! error by `max|G̃_i| / K_P,i` (asserted within 15 % for the PD-type controllers).

mod common;

use common::*;
use zerog_controllers::*;
use zerog_dynamics::{Model, Workspace, gravity_torque};

/// (name, ground run, space run) for every controller.
fn pairs(estimated: &Model<f64, 6>) -> Vec<(&'static str, Run, Run)> {
    let truth = true_plant();
    let space_truth = truth.without_gravity();
    let trajectory = test_trajectory();
    let inertia = design_inertia(estimated, &trajectory);
    let d = designs(&inertia);
    // Υ from the ground bound, so that both runs use the same gains.
    let vs = switching(
        estimated,
        GravityMode::Ground,
        &truth,
        &trajectory,
        &inertia,
        0.0,
    );
    let vs_layer = switching(
        estimated,
        GravityMode::Ground,
        &truth,
        &trajectory,
        &inertia,
        3.0,
    );
    let both = |law_run: &dyn Fn(GravityMode, &Model<f64, 6>) -> Run| {
        (
            law_run(GravityMode::Ground, &truth),
            law_run(GravityMode::Space, &space_truth),
        )
    };
    let mut out = Vec::new();
    let (g, s) = both(&|mode, plant| {
        let c = Controller::new(
            estimated,
            mode,
            trajectory,
            PdPlusLaw::new(d.pd).unwrap(),
            &safety(),
        );
        run(c.unwrap(), plant, 1)
    });
    out.push(("PD+", g, s));
    let (g, s) = both(&|mode, plant| {
        let law = VariableStructureLaw::new(d.pd, vs).unwrap();
        run(
            Controller::new(estimated, mode, trajectory, law, &safety()).unwrap(),
            plant,
            1,
        )
    });
    out.push(("VS (sign)", g, s));
    let (g, s) = both(&|mode, plant| {
        let law = VariableStructureLaw::new(d.pd, vs_layer).unwrap();
        run(
            Controller::new(estimated, mode, trajectory, law, &safety()).unwrap(),
            plant,
            1,
        )
    });
    out.push(("VS (layer 3)", g, s));
    let (g, s) = both(&|mode, plant| {
        let law = CascadeLaw::new(&d.cascade).unwrap();
        run(
            Controller::new(estimated, mode, trajectory, law, &safety()).unwrap(),
            plant,
            1,
        )
    });
    out.push(("cascade", g, s));
    let (g, s) = both(&|mode, plant| {
        let law = ComputedTorqueLaw::new(d.computed_torque).unwrap();
        run(
            Controller::new(estimated, mode, trajectory, law, &safety()).unwrap(),
            plant,
            1,
        )
    });
    out.push(("computed torque", g, s));
    out
}

fn print_pair(name: &str, ground: &Run, space: &Run, difference: &V6) {
    println!("{name:16} ground {}", fmt(&ground.max_error));
    println!("{:16} space  {}", "", fmt(&space.max_error));
    println!("{:16} |Δe|   {}", "", fmt(difference));
}

fn max_difference(a: &Run, b: &Run) -> V6 {
    a.errors
        .iter()
        .zip(&b.errors)
        .fold(V6::zeros(), |m, (x, y)| m.sup(&(x - y).abs()))
}

#[test]
fn with_an_exact_gravity_model_ground_predicts_space_within_one_percent() {
    let estimated = estimated_model(0.0);
    for (name, ground, space) in pairs(&estimated) {
        let difference = max_difference(&ground, &space);
        print_pair(name, &ground, &space, &difference);
        for i in 0..6 {
            if name == "VS (sign)" {
                // A discontinuous law turns the 0.4 % difference into another (equally
                // good) switching sequence: compare the envelopes, not the samples.
                let envelope = (ground.max_error[i] - space.max_error[i]).abs();
                assert!(
                    envelope <= 0.03 * space.max_error[i],
                    "{name}: joint {}: max|e| ground {:.3e}, space {:.3e}",
                    i + 1,
                    ground.max_error[i],
                    space.max_error[i]
                );
            } else {
                assert!(
                    difference[i] <= 0.01 * space.max_error[i],
                    "{name}: joint {}: ground and space differ by {:.2e} rad on max|e| = {:.2e}",
                    i + 1,
                    difference[i],
                    space.max_error[i]
                );
            }
        }
    }
}

#[test]
fn a_wrong_gravity_model_makes_ground_overstate_space_by_its_error() {
    let estimated = estimated_model(0.2);
    let truth = true_plant();
    let trajectory = test_trajectory();
    let d = designs(&design_inertia(&estimated, &trajectory));
    let mut workspace = Workspace::new();
    let mut gravity_error = V6::zeros();
    for k in 0..=3000 {
        let q = trajectory.sample(k as f64 * 0.01).q;
        let g_hat = gravity_torque(&estimated, &mut workspace, &q);
        let g = gravity_torque(&truth, &mut workspace, &q);
        gravity_error = gravity_error.sup(&(g_hat - g).abs());
    }
    let predicted = gravity_error.component_div(&d.pd.kp);
    println!("predicted max|G̃|/K_P {}", fmt(&predicted));
    for (name, ground, space) in pairs(&estimated) {
        let difference = max_difference(&ground, &space);
        print_pair(name, &ground, &space, &difference);
        if name == "PD+" || name == "cascade" {
            for i in 0..6 {
                let slack = 0.15 * predicted[i] + 0.01 * space.max_error[i];
                assert!(
                    (difference[i] - predicted[i]).abs() <= slack,
                    "{name}: joint {}: |Δe| {:.3e}, predicted {:.3e}",
                    i + 1,
                    difference[i],
                    predicted[i]
                );
            }
            // And the ground test is pessimistic where gravity loads the joint.
            assert!(
                ground.max_error[1] > 1.1 * space.max_error[1],
                "{name}: joint 2"
            );
        }
    }
}
