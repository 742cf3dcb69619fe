//! The URDF loader: chain selection, merging, and a typed error or warning for every bad input.

mod common;

use common::FIXTURES;
use zerog_dynamics::nalgebra::SVector;
use zerog_dynamics::{
    ChainSelection, JointKind, LoadError, LoadWarning, Model, ModelError, RobotDescription,
    Workspace, default_robot_description, gravity_torque,
};

fn load(text: &str) -> Result<RobotDescription, LoadError> {
    RobotDescription::from_urdf_str(text, &ChainSelection::default())
}

fn link(name: &str, mass: f64, inertia: &str) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="0.1 0 0" rpy="0 0 0"/><mass value="{mass}"/><inertia {inertia}/></inertial></link>"#
    )
}

const GOOD_INERTIA: &str = r#"ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1""#;

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="2"/>{extra}</joint>"#
    )
}

/// base → a (j1) → b (j2), with `j2` of the given kind and extras.
fn two_link(kind2: &str, extra2: &str, mass_b: f64, inertia_b: &str) -> String {
    format!(
        r#"<robot name="t">{}{}{}{}{}</robot>"#,
        link("base", 1.0, GOOD_INERTIA),
        link("a", 2.0, GOOD_INERTIA),
        link("b", mass_b, inertia_b),
        joint("j1", "revolute", "base", "a", ""),
        joint("j2", kind2, "a", "b", extra2)
    )
}

#[test]
fn default_robot_loads_with_the_expected_chain_and_warnings() {
    let d = default_robot_description();
    assert_eq!(d.dof(), 6);
    assert_eq!(d.base, "base_link");
    assert_eq!(
        d.joint_names,
        [
            "joint_a1", "joint_a2", "joint_a3", "joint_a4", "joint_a5", "joint_a6"
        ]
    );
    // tool0 and Link1 hang on fixed joints: merged, and the single moving leaf is link_6.
    assert_eq!(d.tip, "link_6");
    // effort="0" on every joint means unknown: a warning each, and no effort limit.
    let unknown = d
        .warnings
        .iter()
        .filter(|w| matches!(w, LoadWarning::UnknownEffortLimit { .. }))
        .count();
    assert_eq!(unknown, 6);
    assert!(d.joints.iter().all(|j| j.limits.effort.is_none()));
    assert!(d.joints.iter().all(|j| j.limits.velocity.is_some()));
    // The KR210's masses, as in the file.
    let masses: Vec<f64> = d.joints.iter().map(|j| j.body.mass).collect();
    assert_eq!(masses, [1385.5, 958.62, 710.03, 173.73, 72.17, 6.3154]);
}

#[test]
fn kr210_with_explicit_tip_tool0_is_the_same_model() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/data/kr210l150.urdf"))
        .unwrap();
    let sel = ChainSelection {
        base: Some("base_link"),
        tip: Some("tool0"),
    };
    let explicit: Model<f64, 6> = RobotDescription::from_urdf_str(&text, &sel)
        .unwrap()
        .to_model()
        .unwrap();
    assert_eq!(explicit, Model::<f64, 6>::default_robot());
}

#[test]
fn not_urdf() {
    assert!(matches!(
        load("this is not xml"),
        Err(LoadError::NotUrdf { .. })
    ));
    assert!(matches!(
        load("<html><body/></html>"),
        Err(LoadError::NotUrdf { .. })
    ));
}

#[test]
fn missing_file_is_an_io_error_naming_the_path() {
    let e = RobotDescription::from_urdf_file("/no/such/arm.urdf", &ChainSelection::default())
        .unwrap_err();
    assert!(matches!(&e, LoadError::Io { path, .. } if path == "/no/such/arm.urdf"));
    assert!(e.to_string().contains("/no/such/arm.urdf"));
}

#[test]
fn branch_without_tip_is_ambiguous_and_a_tip_resolves_it() {
    let text = format!(
        r#"<robot name="t">{}{}{}{}{}{}</robot>"#,
        link("base", 1.0, GOOD_INERTIA),
        link("a", 2.0, GOOD_INERTIA),
        link("left", 1.0, GOOD_INERTIA),
        link("right", 1.0, GOOD_INERTIA),
        joint("j1", "revolute", "base", "a", "") + &joint("jl", "revolute", "a", "left", ""),
        joint("jr", "prismatic", "a", "right", "")
    );
    match load(&text) {
        Err(LoadError::AmbiguousTip {
            branch_link,
            candidates,
        }) => {
            assert_eq!(branch_link, "a");
            assert_eq!(candidates.len(), 2);
            assert!(
                candidates.contains(&"left".to_string())
                    && candidates.contains(&"right".to_string())
            );
        }
        other => panic!("expected AmbiguousTip, got {other:?}"),
    }
    let d = RobotDescription::from_urdf_str(
        &text,
        &ChainSelection {
            base: None,
            tip: Some("left"),
        },
    )
    .unwrap();
    assert_eq!(d.joint_names, ["j1", "jl"]);
    // The other branch is locked at q = 0, with a warning, and its mass stays on link a.
    assert!(
        d.warnings
            .contains(&LoadWarning::LockedJoint { joint: "jr".into() })
    );
    assert_eq!(d.joints[0].body.mass, 3.0);
}

#[test]
fn floating_planar_and_spherical_joints_are_rejected() {
    for kind in ["floating", "planar"] {
        match load(&two_link(kind, "", 1.0, GOOD_INERTIA)) {
            Err(LoadError::UnsupportedJoint {
                joint,
                kind: k,
                line,
            }) => {
                assert_eq!(line, 1);
                assert_eq!(joint, "j2");
                assert_eq!(k, kind);
            }
            other => panic!("{kind}: expected UnsupportedJoint, got {other:?}"),
        }
    }
}

#[test]
fn mimic_joint_on_the_chain_is_rejected() {
    let e = load(&two_link(
        "revolute",
        r#"<mimic joint="j1" multiplier="1" offset="0"/>"#,
        1.0,
        GOOD_INERTIA,
    ))
    .unwrap_err();
    assert_eq!(
        e,
        LoadError::MimicJoint {
            joint: "j2".into(),
            mimics: "j1".into(),
            line: 1
        }
    );
}

#[test]
fn negative_mass_is_rejected() {
    let e = load(&two_link("revolute", "", -1.0, GOOD_INERTIA)).unwrap_err();
    assert_eq!(
        e,
        LoadError::NegativeMass {
            link: "b".into(),
            mass: -1.0,
            line: 1
        }
    );
    assert!(e.to_string().contains("\"b\"") && e.to_string().contains(">= 0"));
}

#[test]
fn inertia_not_positive_semidefinite_is_a_warning() {
    let bad = r#"ixx="-0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1""#;
    let d = load(&two_link("revolute", "", 1.0, bad)).unwrap();
    assert!(d.warnings.iter().any(
        |w| matches!(w, LoadWarning::InertiaNotPositiveSemidefinite { link, .. } if link == "b")
    ));
    assert!(d.to_model::<f64, 2>().is_ok(), "still usable");
}

#[test]
fn triangle_inequality_violation_is_a_warning() {
    let bad = r#"ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.5""#;
    let d = load(&two_link("revolute", "", 1.0, bad)).unwrap();
    assert!(d.warnings.iter().any(|w| matches!(w, LoadWarning::InertiaTriangleInequality { link, principal_moments } if link == "b" && principal_moments[2] == 0.5)));
}

#[test]
fn effort_zero_means_unknown() {
    let text =
        two_link("revolute", "", 1.0, GOOD_INERTIA).replace(r#"effort="10""#, r#"effort="0""#);
    let d = load(&text).unwrap();
    assert!(
        d.warnings
            .contains(&LoadWarning::UnknownEffortLimit { joint: "j1".into() })
    );
    assert_eq!(d.joints[0].limits.effort, None);
}

#[test]
fn dynamics_tags_give_friction_and_a_negative_coefficient_is_a_warning() {
    let d = load(&two_link(
        "revolute",
        r#"<dynamics damping="0.7" friction="1.5"/>"#,
        1.0,
        GOOD_INERTIA,
    ))
    .unwrap();
    assert_eq!(d.joints[1].drive.viscous, 0.7);
    assert_eq!(d.joints[1].drive.coulomb, 1.5);
    // An identified URDF with a negative estimate (Pinocchio reads it): the negative
    // coefficient is not used (0 in the model, whose friction must be >= 0), the other one is,
    // and a warning names the joint, the attribute, the value and the line.
    let d = load(&two_link(
        "revolute",
        r#"<dynamics damping="-0.7" friction="1.5"/>"#,
        1.0,
        GOOD_INERTIA,
    ))
    .unwrap();
    assert_eq!(d.joints[1].drive.viscous, 0.0);
    assert_eq!(d.joints[1].drive.coulomb, 1.5);
    let warning = LoadWarning::NegativeDynamics {
        joint: "j2".into(),
        attribute: "damping",
        value: -0.7,
        line: 1,
    };
    assert!(d.warnings.contains(&warning), "{:?}", d.warnings);
    assert_eq!(
        warning.to_string(),
        r#"joint "j2" has <dynamics damping="-0.7">, negative: not used, the model's viscous friction of this joint is 0 as it must be >= 0 (line 1)"#
    );
    // Still an error: a value that is no number, or beyond any physical bound.
    assert!(matches!(
        load(&two_link("revolute", r#"<dynamics friction="nan"/>"#, 1.0, GOOD_INERTIA)),
        Err(LoadError::NonFinite { element, line: Some(1) }) if element == r#"joint "j2" <dynamics friction>"#
    ));
    assert!(matches!(
        load(&two_link(
            "revolute",
            r#"<dynamics damping="-1e9"/>"#,
            1.0,
            GOOD_INERTIA
        )),
        Err(LoadError::OutOfRange { .. })
    ));
}

/// base → a (j1) → b (j2) written one element per line, as files are.
const MULTILINE: &str = r#"<?xml version="1.0"?>
<robot name="lines">
  <link name="base"/>
  <link name="a">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
    <visual><geometry><mesh/></geometry><material name="m"><texture/></material></visual>
  </link>
  <link name="b">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="a"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
    <safety_controller soft_lower_limit="-1"/>
  </joint>
  <joint name="j2" type="revolute">
    <origin xyz="0 0 0.3"/>
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
  </joint>
  <gazebo reference="a"><material>Gazebo/Grey</material></gazebo>
</robot>
"#;

#[test]
fn a_repeated_origin_is_read_as_urdfdom_reads_it_the_first_with_a_warning() {
    // ROS's urdfdom (and so Pinocchio) takes the first <origin> of a joint: the second is
    // ignored, with a warning naming the joint and the lines.
    let twice = MULTILINE.replacen(
        r#"    <origin xyz="0 0 0.3"/>"#,
        "    <origin xyz=\"0 0 0.3\"/>\n    <origin xyz=\"5 5 5\" rpy=\"1 0 0\"/>",
        1,
    );
    let d = load(&twice).unwrap();
    assert_eq!(
        d.joints[1].translation,
        SVector::<f64, 3>::new(0.0, 0.0, 0.3)
    );
    assert_eq!(
        d.joints[1].rotation,
        zerog_dynamics::nalgebra::Matrix3::identity()
    );
    let warning = LoadWarning::DuplicateElement {
        owner: "joint",
        name: "j2".into(),
        line: 25,
        element: "origin",
        lines: vec![26, 27],
    };
    assert_eq!(d.warnings, std::slice::from_ref(&warning));
    assert_eq!(
        warning.to_string(),
        r#"joint "j2" (line 25) has 2 <origin> elements (lines 26, 27): the first is used, as ROS's urdfdom reads it"#
    );
    // The same rule inside a link's <inertial>: the first <mass> counts.
    let masses = MULTILINE.replacen(
        r#"      <mass value="1"/>"#,
        "      <mass value=\"1\"/>\n      <mass value=\"7\"/>",
        1,
    );
    let d = load(&masses).unwrap();
    assert_eq!(d.joints[1].body.mass, 1.0);
    assert!(matches!(
        &d.warnings[..],
        [LoadWarning::DuplicateElement { owner: "link", name, element: "inertial/mass", lines, .. }]
            if name == "b" && lines == &[14, 15]
    ));
    assert!(
        d.warnings[0]
            .to_string()
            .contains("2 <mass> elements in its <inertial>")
    );
}

#[test]
fn elements_the_model_does_not_read_are_not_parsed() {
    // A <mesh> and a <texture> without a file name, a <safety_controller> without
    // k_velocity, a <gazebo> extension: urdf-rs refuses the first three, and none is used by
    // the dynamics, so the file loads (as Pinocchio loads it), with no warning.
    let d = load(MULTILINE).unwrap();
    assert_eq!(d.joint_names, ["j1", "j2"]);
    assert_eq!(d.warnings, []);
    assert_eq!(d.joints[0].body.mass, 2.0);
}

#[test]
fn errors_name_the_element_and_its_line() {
    let bad_axis = MULTILINE.replacen(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0 0"/>"#, 1);
    let e = load(&bad_axis).unwrap_err();
    assert_eq!(
        e,
        LoadError::ZeroAxis {
            joint: "j2".into(),
            line: 29
        }
    );
    assert!(e.to_string().ends_with("(line 29)"), "{e}");
    let negative_mass = MULTILINE.replacen(r#"<mass value="1"/>"#, r#"<mass value="-1"/>"#, 1);
    assert!(matches!(
        load(&negative_mass),
        Err(LoadError::NegativeMass { line: 14, .. })
    ));
    let unknown_parent = MULTILINE.replacen(r#"<parent link="a"/>"#, r#"<parent link="q"/>"#, 1);
    let e = load(&unknown_parent).unwrap_err().to_string();
    assert!(
        e.contains(r#"joint "j2" names parent link "q", which is not defined (line 27)"#),
        "{e}"
    );
    // What urdf-rs itself refuses is located by the link or joint it is in.
    let no_velocity = MULTILINE.replacen(
        r#"effort="10" velocity="2"/>
  </joint>
  <gazebo"#,
        r#"effort="10"/>
  </joint>
  <gazebo"#,
        1,
    );
    match load(&no_velocity) {
        Err(LoadError::NotUrdf { message }) => {
            assert!(
                message.starts_with(r#"joint "j2" (line 25): "#),
                "{message}"
            )
        }
        other => panic!("expected NotUrdf, got {other:?}"),
    }
    // An absurdly long name is cut in the message (the error keeps it whole).
    let long = "n".repeat(10_000);
    let e = load(&bad_axis.replace(r#"name="j2""#, &format!(r#"name="{long}""#))).unwrap_err();
    assert!(matches!(&e, LoadError::ZeroAxis { joint, .. } if joint == &long));
    assert!(e.to_string().len() < 300, "{e}");
}

#[test]
fn continuous_and_prismatic_joints() {
    let d = load(&two_link("continuous", "", 1.0, GOOD_INERTIA)).unwrap();
    assert!(d.joints[1].continuous);
    assert_eq!(d.joints[1].limits.lower, f64::NEG_INFINITY);
    let d = load(&two_link("prismatic", "", 1.0, GOOD_INERTIA)).unwrap();
    assert_eq!(d.joints[1].kind, JointKind::Prismatic);
}

#[test]
fn non_finite_values_are_rejected_naming_the_element() {
    let text =
        two_link("revolute", "", 1.0, GOOD_INERTIA).replacen(r#"ixx="0.1""#, r#"ixx="nan""#, 1);
    match load(&text) {
        Err(LoadError::NonFinite { element, .. }) => assert!(
            element.contains("base") && element.contains("ixx"),
            "{element}"
        ),
        other => panic!("expected NonFinite, got {other:?}"),
    }
}

#[test]
fn zero_axis_is_rejected_and_non_unit_axis_normalised() {
    let text = two_link("revolute", "", 1.0, GOOD_INERTIA);
    let zero = text.replacen(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 0"/>"#, 1);
    assert_eq!(
        load(&zero).unwrap_err(),
        LoadError::ZeroAxis {
            joint: "j1".into(),
            line: 1
        }
    );
    let long = text.replacen(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 2"/>"#, 1);
    let d = load(&long).unwrap();
    assert_eq!(d.joints[0].axis.z, 1.0);
    assert!(d.warnings.contains(&LoadWarning::AxisNormalised {
        joint: "j1".into(),
        length: 2.0
    }));
}

/// A description edited after loading (its fields are public) is checked again by the model,
/// whose error names the joint by its URDF name, not as a non-finite value.
#[test]
fn a_description_the_model_refuses_names_the_joint_and_keeps_the_model_error() {
    let mut d = load(&two_link("revolute", "", 1.0, GOOD_INERTIA)).unwrap();
    d.joints[1].axis.x = 1.0;
    let e = d.to_model::<f64, 2>().unwrap_err();
    assert_eq!(
        e,
        LoadError::InvalidModel {
            joint: Some("j2".into()),
            source: ModelError::AxisNotUnit { joint: 1 }
        }
    );
    assert!(e.to_string().starts_with(r#"joint "j2": "#), "{e}");
    assert!(std::error::Error::source(&e).is_some());

    let mut d = load(&two_link("revolute", "", 1.0, GOOD_INERTIA)).unwrap();
    d.gravity = [0.0, 0.0, f64::NAN];
    assert_eq!(
        d.to_model::<f64, 2>().unwrap_err(),
        LoadError::InvalidModel {
            joint: None,
            source: ModelError::NonFiniteGravity
        }
    );
}

#[test]
fn unknown_links_and_tip_above_base() {
    let text = two_link("revolute", "", 1.0, GOOD_INERTIA);
    let e = RobotDescription::from_urdf_str(
        &text,
        &ChainSelection {
            base: None,
            tip: Some("nope"),
        },
    )
    .unwrap_err();
    assert_eq!(
        e,
        LoadError::UnknownLink {
            role: "tip",
            name: "nope".into()
        }
    );
    let e = RobotDescription::from_urdf_str(
        &text,
        &ChainSelection {
            base: Some("b"),
            tip: Some("a"),
        },
    )
    .unwrap_err();
    assert!(matches!(e, LoadError::TipNotBelowBase { .. }));
    // A chain from a later base: joints above it are part of the fixed world.
    let d = RobotDescription::from_urdf_str(
        &text,
        &ChainSelection {
            base: Some("a"),
            tip: None,
        },
    )
    .unwrap();
    assert_eq!(d.joint_names, ["j2"]);
}

#[test]
fn two_parents_or_two_roots_is_not_a_tree() {
    let text = format!(
        r#"<robot name="t">{}{}{}{}</robot>"#,
        link("base", 1.0, GOOD_INERTIA),
        link("a", 2.0, GOOD_INERTIA),
        link("stray", 1.0, GOOD_INERTIA),
        joint("j1", "revolute", "base", "a", "")
    );
    assert!(matches!(load(&text), Err(LoadError::NotATree { .. })));
    let twice = two_link("revolute", "", 1.0, GOOD_INERTIA).replace(
        "</robot>",
        &(joint("j3", "revolute", "base", "b", "") + "</robot>"),
    );
    assert!(matches!(load(&twice), Err(LoadError::NotATree { .. })));
}

#[test]
fn dof_mismatch_is_typed() {
    let d = default_robot_description();
    assert_eq!(
        d.to_model::<f64, 7>().unwrap_err(),
        LoadError::DofMismatch {
            expected: 7,
            found: 6
        }
    );
}

#[test]
fn fixed_joint_merging_moves_and_rotates_inertia() {
    // A 2 kg point-like body on a fixed joint rotated 90° about z and offset along x must land
    // on the parent at the composed position, with the parallel-axis term.
    let text = format!(
        r#"<robot name="t">{}{}{}{}<joint name="f" type="fixed"><parent link="a"/><child link="tool"/><origin xyz="0.5 0 0" rpy="0 0 1.5707963267948966"/></joint></robot>"#,
        link("base", 1.0, GOOD_INERTIA),
        link(
            "a",
            0.0,
            r#"ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0""#
        ),
        link(
            "tool",
            2.0,
            r#"ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03""#
        ),
        joint("j1", "revolute", "base", "a", "")
    );
    let d = load(&text).unwrap();
    let body = d.joints[0].body;
    assert_eq!(body.mass, 2.0);
    // The tool's com is at x = 0.1 in its own frame, i.e. (0.5, 0.1, 0) in a's frame.
    let c = body.com();
    assert!((c - zerog_dynamics::nalgebra::Vector3::new(0.5, 0.1, 0.0)).norm() < 1e-15);
    // About the com, the tool's x and y axes are swapped by the 90° turn.
    let ic = body.inertia_about_com();
    assert!(
        (ic[(0, 0)] - 0.02).abs() < 1e-15
            && (ic[(1, 1)] - 0.01).abs() < 1e-15
            && (ic[(2, 2)] - 0.03).abs() < 1e-15
    );
}

#[test]
fn every_fixture_robot_loads() {
    for (name, tip) in [
        ("ur3", None),
        ("ur5", None),
        ("ur10", None),
        ("xarm7", None),
        ("panda", Some("panda_hand")),
        ("kinova", None),
        ("z1", Some("gripperStator")),
        ("so100", Some("gripper")),
    ] {
        let path = format!("{FIXTURES}/urdf/{name}.urdf");
        let d = RobotDescription::from_urdf_file(&path, &ChainSelection { base: None, tip })
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(d.dof() >= 5, "{name}");
        let mut ws = Workspace::<f64, 6>::new();
        if let Ok(m) = d.to_model::<f64, 6>() {
            assert!(
                gravity_torque(&m, &mut ws, &SVector::zeros())
                    .iter()
                    .all(|t| t.is_finite())
            );
        }
    }
}
