//! Hostile and careless URDF input: documents past the size, depth and count limits (refused
//! before parsing, on a thread with a small stack), implausible numbers, contradictory limits,
//! non-regular files, and error messages that do not echo a file's content.

use std::path::PathBuf;

use zerog_dynamics::nalgebra::SVector;
use zerog_dynamics::{
    ChainSelection, DocumentLimit, LoadError, MAX_URDF_ATTRIBUTES, MAX_URDF_BYTES, MAX_URDF_DEPTH,
    MAX_URDF_ELEMENTS, MAX_URDF_INERTIA, MAX_URDF_JOINTS, MAX_URDF_LINKS, MAX_URDF_MASS, Model,
    RobotDescription, Workspace, rnea,
};

/// A small thread stack, like a Python thread's: what loads or is refused here does so without
/// needing the main thread's 8 MiB.
const SMALL_STACK: usize = 2 << 20;

fn on_small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(SMALL_STACK)
        .spawn(f)
        .unwrap()
        .join()
        .expect("the loader ran to the end on a 2 MiB stack")
}

fn load(text: &str) -> Result<RobotDescription, LoadError> {
    RobotDescription::from_urdf_str(text, &ChainSelection::default())
}

fn load_small_stack(text: String) -> Result<RobotDescription, LoadError> {
    on_small_stack(move || load(&text))
}

const INERTIAL: &str = r#"<inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#;

/// A chain of `links` links; joint `i` is revolute when `revolute(i)`, else fixed.
fn chain(links: usize, revolute: impl Fn(usize) -> bool) -> String {
    let mut s = String::from(r#"<robot name="chain">"#);
    for i in 0..links {
        s += &format!(r#"<link name="l{i}">{INERTIAL}</link>"#);
    }
    for i in 1..links {
        let kind = if revolute(i) { "revolute" } else { "fixed" };
        s += &format!(
            r#"<joint name="j{i}" type="{kind}"><parent link="l{}"/><child link="l{i}"/><origin xyz="0 0 0.01"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
            i - 1
        );
    }
    s + "</robot>"
}

/// `<robot>` holding `depth - 1` nested `<gazebo>` extension elements (urdf-rs ignores them).
fn nested(depth: usize) -> String {
    let inner = depth - 1;
    format!(
        r#"<robot name="deep"><link name="base"/>{}{}</robot>"#,
        "<gazebo>".repeat(inner),
        "</gazebo>".repeat(inner)
    )
}

fn limit_error(result: Result<RobotDescription, LoadError>) -> (DocumentLimit, Option<u64>, u64) {
    match result {
        Err(LoadError::LimitExceeded { limit, found, max }) => (limit, found, max),
        other => panic!("expected LimitExceeded, got {other:?}"),
    }
}

#[test]
fn a_chain_at_the_link_limit_loads_on_a_small_stack() {
    // The recursive walk of the chain overflowed the stack at about 5 000 links.
    let d = load_small_stack(chain(MAX_URDF_LINKS, |_| true)).unwrap();
    assert_eq!(d.dof(), MAX_URDF_LINKS - 1);
    assert_eq!(
        d.joint_names.last().unwrap(),
        &format!("j{}", MAX_URDF_LINKS - 1)
    );
    // Mostly fixed joints: the links merge into the few bodies, found without recursion.
    let d = load_small_stack(chain(MAX_URDF_LINKS, |i| i % 1000 == 0)).unwrap();
    assert_eq!(d.joint_names, ["j1000", "j2000", "j3000", "j4000"]);
    // Each body holds the 1 kg links from its joint to the next.
    assert_eq!(d.joints[0].body.mass, 1000.0);
    assert_eq!(d.joints[3].body.mass, (MAX_URDF_LINKS - 4000) as f64);
}

#[test]
fn one_link_or_joint_past_the_limit_is_refused_naming_it() {
    let (limit, found, max) = limit_error(load_small_stack(chain(MAX_URDF_LINKS + 1, |_| true)));
    assert_eq!(
        (limit, found, max),
        (
            DocumentLimit::Links,
            Some(MAX_URDF_LINKS as u64 + 1),
            MAX_URDF_LINKS as u64
        )
    );
    // Joints are counted on their own (here with a single link, so the link count passes).
    let mut s = String::from(r#"<robot name="j"><link name="a"/>"#);
    for i in 0..=MAX_URDF_JOINTS {
        s += &format!(
            r#"<joint name="j{i}" type="fixed"><parent link="a"/><child link="a"/></joint>"#
        );
    }
    s += "</robot>";
    let e = load(&s).unwrap_err();
    assert_eq!(
        e,
        LoadError::LimitExceeded {
            limit: DocumentLimit::Joints,
            found: Some(MAX_URDF_JOINTS as u64 + 1),
            max: MAX_URDF_JOINTS as u64
        }
    );
    assert_eq!(
        e.to_string(),
        "the URDF's number of <joint> elements is 4097, over the limit of 4096"
    );
}

#[test]
fn nesting_at_the_depth_limit_loads_and_deeper_is_refused_before_parsing() {
    assert_eq!(load_small_stack(nested(MAX_URDF_DEPTH)).unwrap_err(), {
        // Loads as far as the chain: one link and no joint.
        LoadError::NoMovableJoints {
            base: "base".into(),
            tip: "base".into(),
        }
    });
    let e = load_small_stack(nested(MAX_URDF_DEPTH + 1)).unwrap_err();
    assert_eq!(
        e,
        LoadError::LimitExceeded {
            limit: DocumentLimit::Depth,
            found: Some(MAX_URDF_DEPTH as u64 + 1),
            max: MAX_URDF_DEPTH as u64
        }
    );
    assert!(
        e.to_string()
            .contains("XML nesting depth is 65 levels, over the limit of 64")
    );
    // urdf-rs overflowed the stack at about 13 000 levels; 100 000 is refused at level 65.
    let (limit, ..) = limit_error(load_small_stack(nested(100_000)));
    assert_eq!(limit, DocumentLimit::Depth);
    // Depth inside comments and CDATA is text, not nesting.
    let hidden = format!(
        r#"<robot name="c"><link name="base"/><!-- {} --><gazebo><![CDATA[{}]]></gazebo></robot>"#,
        "<a>".repeat(1000),
        "<b>".repeat(1000)
    );
    assert!(matches!(
        load(&hidden),
        Err(LoadError::NoMovableJoints { .. })
    ));
}

#[test]
fn elements_up_to_the_limit_load_and_one_more_is_refused() {
    // `<robot>`, `<link>`, `<gazebo>` and the empty elements inside it.
    let text = |elements: usize| {
        format!(
            r#"<robot name="many"><link name="base"/><gazebo>{}</gazebo></robot>"#,
            "<a/>".repeat(elements - 3)
        )
    };
    assert!(matches!(
        load(&text(MAX_URDF_ELEMENTS)),
        Err(LoadError::NoMovableJoints { .. })
    ));
    assert_eq!(
        load(&text(MAX_URDF_ELEMENTS + 1)).unwrap_err(),
        LoadError::LimitExceeded {
            limit: DocumentLimit::Elements,
            found: Some(MAX_URDF_ELEMENTS as u64 + 1),
            max: MAX_URDF_ELEMENTS as u64
        }
    );
}

#[test]
fn attributes_up_to_the_limit_load_and_one_more_is_refused() {
    // `<robot name>` and `<link name>`, then one element holding the rest.
    let text = |attributes: usize| {
        let many: String = (0..attributes - 2)
            .map(|i| format!(r#" a{i}="1""#))
            .collect();
        format!(r#"<robot name="many"><link name="base"/><gazebo{many}/></robot>"#)
    };
    assert!(matches!(
        load(&text(MAX_URDF_ATTRIBUTES)),
        Err(LoadError::NoMovableJoints { .. })
    ));
    assert_eq!(
        load(&text(MAX_URDF_ATTRIBUTES + 1)).unwrap_err(),
        LoadError::LimitExceeded {
            limit: DocumentLimit::Attributes,
            found: Some(MAX_URDF_ATTRIBUTES as u64 + 1),
            max: MAX_URDF_ATTRIBUTES as u64
        }
    );
    // A duplicated attribute is not XML (urdf-rs's parser says so).
    assert!(matches!(
        load(r#"<robot name="a" name="b"><link name="base"/></robot>"#),
        Err(LoadError::NotUrdf { message }) if message.contains("Duplicate attribute")
    ));
    // An attribute without a value is not either.
    assert!(matches!(
        load(r#"<robot name><link name="base"/></robot>"#),
        Err(LoadError::NotUrdf { message }) if message.starts_with("malformed XML attribute in element at byte")
    ));
}

#[test]
fn a_document_over_the_size_limit_is_refused_unparsed() {
    let mut text = chain(3, |_| true);
    let close = text.len() - "</robot>".len();
    // Padded with a comment to one byte past the limit.
    let pad = MAX_URDF_BYTES + 1 - text.len() - "<!---->".len();
    text.insert_str(close, &format!("<!--{}-->", " ".repeat(pad)));
    assert_eq!(text.len(), MAX_URDF_BYTES + 1);
    let (limit, found, max) = limit_error(load(&text));
    assert_eq!(
        (limit, found, max),
        (
            DocumentLimit::Bytes,
            Some(MAX_URDF_BYTES as u64 + 1),
            MAX_URDF_BYTES as u64
        )
    );
    // One byte less loads.
    text.replace_range(close + 4..close + 5, "");
    assert_eq!(load(&text).unwrap().dof(), 2);
}

#[test]
fn a_second_root_element_or_stray_text_is_refused() {
    let one = chain(2, |_| true);
    assert_eq!(load(&one).unwrap().dof(), 1);
    let e = load(&format!("{one}\n{one}")).unwrap_err();
    assert_eq!(
        e,
        LoadError::NotUrdf {
            message: "a second root element <robot> after </robot>: expected one <robot> document"
                .into()
        }
    );
    assert!(
        matches!(load(&format!("{one} trailing")), Err(LoadError::NotUrdf { message }) if message.contains("text after the root element"))
    );
    assert_eq!(load(&format!("{one}<!-- fine -->\n")).unwrap().dof(), 1);
}

#[test]
fn errors_do_not_echo_the_file_content() {
    let passwd =
        "root:x:0:0:root:/root:/bin/bash\ndaemon:x:1:1:daemon:/usr/sbin:/usr/sbin/nologin\n";
    let e = load(passwd).unwrap_err().to_string();
    assert!(!e.contains("root:x"), "{e}");
    assert!(e.contains("text before the root element at byte 0"), "{e}");
    // A huge or binary tag name is cut and escaped.
    let name = format!("secret\u{1}{}", "x".repeat(10_000));
    let e = load(&format!("<{name}/>")).unwrap_err().to_string();
    assert!(e.contains(r"the root element is <secret\u{1}xxx"), "{e}");
    assert!(e.len() < 250, "{} characters: {e}", e.len());
    // A parser error deep in a file gives its position and kind, not the text around it.
    let e = load(&format!(
        "<robot name=\"r\">{}<link></robot>",
        "<!-- p4ssw0rd -->"
    ))
    .unwrap_err()
    .to_string();
    assert!(!e.contains("p4ssw0rd"), "{e}");
    assert!(e.contains("malformed XML at byte"), "{e}");
}

/// The two-link chain of [`chain`] with one element's attribute text replaced.
fn with(find: &str, replace: &str) -> String {
    let text = chain(3, |_| true);
    assert!(text.contains(find), "{find}");
    text.replacen(find, replace, 1)
}

#[test]
fn negative_effort_or_velocity_limits_are_refused_naming_the_joint() {
    let e = load(&with(r#"effort="1""#, r#"effort="-5""#)).unwrap_err();
    assert_eq!(
        e,
        LoadError::NegativeLimit {
            joint: "j1".into(),
            limit: "effort",
            value: -5.0,
            line: 1
        }
    );
    assert!(
        e.to_string()
            .contains(r#"joint "j1" has <limit effort="-5">"#)
    );
    let e = load(&with(r#"velocity="1""#, r#"velocity="-0.5""#)).unwrap_err();
    assert_eq!(
        e,
        LoadError::NegativeLimit {
            joint: "j1".into(),
            limit: "velocity",
            value: -0.5,
            line: 1
        }
    );
    // -0 is zero: an unknown limit, as before.
    assert!(
        load(&with(r#"effort="1""#, r#"effort="-0""#))
            .unwrap()
            .joints[0]
            .limits
            .effort
            .is_none()
    );
}

#[test]
fn inverted_position_limits_are_refused_unless_the_joint_is_continuous() {
    let e = load(&with(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#)).unwrap_err();
    assert_eq!(
        e,
        LoadError::InvertedLimits {
            joint: "j1".into(),
            lower: 1.0,
            upper: -1.0,
            line: 1
        }
    );
    let continuous = with(r#"type="revolute""#, r#"type="continuous""#).replacen(
        r#"lower="-1" upper="1""#,
        r#"lower="1" upper="-1""#,
        1,
    );
    assert!(load(&continuous).unwrap().joints[0].continuous);
}

#[test]
fn implausible_masses_inertias_and_origins_are_refused_naming_the_element() {
    let cases = [
        (
            r#"<mass value="1"/>"#,
            r#"<mass value="1e300"/>"#,
            r#"link "l0" <mass value>"#,
            1e300,
            "kg",
        ),
        (
            r#"ixx="0.1""#,
            r#"ixx="-1e300""#,
            r#"link "l0" <inertia ixx>"#,
            -1e300,
            "kg m²",
        ),
        (
            r#"iyz="0""#,
            r#"iyz="2e6""#,
            r#"link "l0" <inertia iyz>"#,
            2e6,
            "kg m²",
        ),
        (
            r#"<origin xyz="0 0 0.1""#,
            r#"<origin xyz="0 1e300 0.1""#,
            r#"link "l0" <inertial> <origin xyz>"#,
            1e300,
            "m",
        ),
        (
            r#"<origin xyz="0 0 0.01"/>"#,
            r#"<origin xyz="-1e4 0 0"/>"#,
            r#"joint "j1" <origin xyz>"#,
            -1e4,
            "m",
        ),
        (
            r#"<origin xyz="0 0 0.01"/>"#,
            r#"<origin xyz="0 0 0" rpy="0 1e300 0"/>"#,
            r#"joint "j1" <origin rpy>"#,
            1e300,
            "rad",
        ),
    ];
    for (find, replace, element, value, unit) in cases {
        match load(&with(find, replace)) {
            Err(LoadError::OutOfRange {
                element: e,
                value: v,
                unit: u,
                ..
            }) => {
                assert_eq!((e.as_str(), v, u), (element, value, unit), "{replace}");
            }
            other => panic!("{replace}: expected OutOfRange, got {other:?}"),
        }
    }
    let e = load(&with(r#"<mass value="1"/>"#, r#"<mass value="1e300"/>"#)).unwrap_err();
    assert_eq!(
        e.to_string(),
        r#"link "l0" <mass value> is 1e300 kg: expected a magnitude of at most 1e6 kg (line 1)"#
    );
    // Off the chain too: a locked branch's values are checked like the chain's.
    let branch = chain(3, |_| true).replacen(
        "</robot>",
        r#"<link name="side"><inertial><mass value="5e6"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link><joint name="js" type="fixed"><parent link="l1"/><child link="side"/></joint></robot>"#,
        1,
    );
    assert!(
        matches!(load(&branch), Err(LoadError::OutOfRange { element, .. }) if element == r#"link "side" <mass value>"#)
    );
}

#[test]
fn values_at_the_bounds_load_and_give_finite_dynamics() {
    let text = chain(4, |_| true)
        .replace(
            r#"<mass value="1"/>"#,
            &format!(r#"<mass value="{MAX_URDF_MASS}"/>"#),
        )
        .replace(r#"ixx="0.1""#, &format!(r#"ixx="{MAX_URDF_INERTIA}""#))
        .replace(r#"iyy="0.1""#, &format!(r#"iyy="{MAX_URDF_INERTIA}""#))
        .replace(r#"izz="0.1""#, &format!(r#"izz="{MAX_URDF_INERTIA}""#))
        .replace(
            r#"<origin xyz="0 0 0.01"/>"#,
            r#"<origin xyz="1000 -1000 1000" rpy="1000 -1000 1000"/>"#,
        );
    let model: Model<f64, 3> = RobotDescription::from_urdf_str(&text, &ChainSelection::default())
        .unwrap()
        .to_model()
        .unwrap();
    let mut ws = Workspace::new();
    let q = SVector::<f64, 3>::from_element(1.0);
    let tau = rnea(&model, &mut ws, &q, &q, &q);
    assert!(tau.iter().all(|t| t.is_finite()), "{tau}");
}

#[test]
fn a_huge_axis_is_normalised_not_zeroed() {
    let d = load(&with(
        r#"<axis xyz="0 1 0"/>"#,
        r#"<axis xyz="0 1e300 1e300"/>"#,
    ))
    .unwrap();
    let axis = d.joints[0].axis;
    let h = std::f64::consts::FRAC_1_SQRT_2;
    assert!(
        (axis - SVector::<f64, 3>::new(0.0, h, h)).norm() < 1e-15,
        "{axis}"
    );
    let d = load(&with(
        r#"<axis xyz="0 1 0"/>"#,
        r#"<axis xyz="1e-310 0 0"/>"#,
    ))
    .unwrap();
    assert_eq!(d.joints[0].axis, SVector::<f64, 3>::new(1.0, 0.0, 0.0));
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("zerog-urdf-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn load_file(path: impl AsRef<std::path::Path>) -> Result<RobotDescription, LoadError> {
    RobotDescription::from_urdf_file(path, &ChainSelection::default())
}

#[test]
fn non_regular_files_are_refused_saying_what_they_are() {
    let dir = scratch("dir.urdf");
    std::fs::create_dir_all(&dir).unwrap();
    let e = load_file(&dir).unwrap_err();
    assert_eq!(
        e,
        LoadError::NotAFile {
            path: dir.display().to_string(),
            kind: "a directory"
        }
    );
    assert!(
        e.to_string()
            .ends_with("is a directory: expected a regular file")
    );
    let e = load_file("/dev/zero").unwrap_err();
    assert_eq!(
        e,
        LoadError::NotAFile {
            path: "/dev/zero".into(),
            kind: "a character device"
        }
    );
    // A FIFO with no writer: opening it would block forever.
    let fifo = scratch("fifo.urdf");
    let _ = std::fs::remove_file(&fifo);
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    let e = on_small_stack({
        let fifo = fifo.clone();
        move || load_file(fifo).unwrap_err()
    });
    assert!(
        matches!(
            e,
            LoadError::NotAFile {
                kind: "a FIFO (named pipe)",
                ..
            }
        ),
        "{e:?}"
    );
    std::fs::remove_file(&fifo).unwrap();
}

#[test]
fn a_file_over_the_size_limit_is_refused_by_its_metadata() {
    let path = scratch("huge.urdf");
    // Sparse: no disk is written, and the loader must not read it.
    let file = std::fs::File::create(&path).unwrap();
    file.set_len(3 << 30).unwrap();
    let e = load_file(&path).unwrap_err();
    assert_eq!(
        e,
        LoadError::LimitExceeded {
            limit: DocumentLimit::Bytes,
            found: Some(3 << 30),
            max: MAX_URDF_BYTES as u64
        }
    );
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn files_that_are_not_text_or_not_urdf_get_a_typed_error() {
    let path = scratch("binary.urdf");
    std::fs::write(&path, b"<robot name=\"\xff\xfe\"/>").unwrap();
    assert_eq!(
        load_file(&path).unwrap_err(),
        LoadError::NotUrdf {
            message: "not UTF-8 text (an invalid byte at offset 13)".into()
        }
    );
    std::fs::remove_file(&path).unwrap();
    // A /proc file reports size 0 and is read (bounded) to its end.
    let e = load_file("/proc/self/status").unwrap_err();
    assert!(
        matches!(&e, LoadError::NotUrdf { message } if message.starts_with("text before the root element")),
        "{e:?}"
    );
    assert!(!e.to_string().contains("Name:"), "{e}");
    // The text of a real file loads as from_urdf_str loads it.
    let path = scratch("arm.urdf");
    std::fs::write(&path, chain(3, |_| true)).unwrap();
    assert_eq!(
        load_file(&path).unwrap(),
        load(&chain(3, |_| true)).unwrap()
    );
    std::fs::remove_file(&path).unwrap();
}

/// A `<!DOCTYPE>` is refused: quick-xml (the limits scan) skips quoted text inside one, while
/// urdf-rs's parser ends it at the first `>`, so a robot hidden in its quotes would reach
/// urdf-rs unscanned (100 000 levels deep: a stack overflow).
#[test]
fn a_doctype_cannot_hide_a_document_from_the_limits() {
    let hidden = format!(
        "<!DOCTYPE robot SYSTEM \"x><robot>{}{}</robot>\"><robot name=\"r\"><link name=\"l\"/></robot>",
        "<a>".repeat(100_000),
        "</a>".repeat(100_000)
    );
    match load_small_stack(hidden) {
        Err(LoadError::NotUrdf { message }) => assert!(message.contains("DOCTYPE"), "{message}"),
        other => panic!("expected NotUrdf, got {other:?}"),
    }
}
