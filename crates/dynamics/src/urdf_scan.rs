//! The checks a URDF text passes before urdf-rs parses it: its size, its XML nesting depth, its
//! numbers of elements, attributes, `<link>`s and `<joint>`s, and that it is one `<robot>` document.
//! The same pass notes the line of every `<link>` and `<joint>` (errors name them), and cuts the
//! text urdf-rs is given down to the elements zerog reads (see [`scan`]).
//!
//! urdf-rs builds its element tree recursively (RustyXML, then serde-xml-rs again), so a deeply
//! nested document overflows the stack, which no error handling can catch, and a huge one takes
//! minutes before anything is said. This scan runs first: one linear pass with quick-xml's pull
//! reader (the reader urdf-rs itself depends on, so no new parser), which keeps no tree and
//! recurses nowhere; it handles comments, CDATA, processing instructions and doctypes as XML
//! defines them.

extern crate std;
use std::format;
use std::ops::Range;
use std::string::{String, ToString};
use std::vec::Vec;

use quick_xml::events::Event;
use quick_xml::reader::Reader;

use crate::load_error::{DocumentLimit, LoadError, LoadWarning};

/// The largest URDF text read [bytes]: 64 MiB, the bench's limit for a `--urdf` file too. Arm
/// URDFs are 8 to 25 kB (meshes live in separate files). urdf-rs holds several copies of the
/// document: one this large in comments or attribute text takes it 2 to 3 s and 500 MB; the
/// element and attribute limits below bound the costlier kind of content.
pub const MAX_URDF_BYTES: usize = 64 << 20;

/// The most XML elements accepted: 131 072. An arm's URDF has 150 to 350; [`MAX_URDF_LINKS`]
/// links described in full (visual, collision, inertial, a joint each) about 80 000. urdf-rs
/// spends about 3 µs and 600 bytes per element, so this bounds its work to half a second
/// however small the elements are.
pub const MAX_URDF_ELEMENTS: usize = 1 << 17;

/// The most XML attributes accepted, over the whole document: 262 144, two per element at the
/// element limit (URDFs have one to two). urdf-rs spends 2 to 3 µs on each: half a second at
/// most.
pub const MAX_URDF_ATTRIBUTES: usize = 1 << 18;

/// The deepest XML element nesting accepted: 64. A URDF is shallow (`robot > link > visual >
/// geometry > mesh` is 5; `<gazebo>` and `<transmission>` extensions add a few levels), and 64
/// levels of urdf-rs's recursion fit in any thread's stack.
pub const MAX_URDF_DEPTH: usize = 64;

/// The most `<link>` elements accepted: 4 096. Arms have tens, full humanoids with hands a few
/// hundred; the chain walk is iterative, so the bound only keeps loading time in milliseconds.
pub const MAX_URDF_LINKS: usize = 4096;

/// The most `<joint>` elements accepted: 4 096 (see [`MAX_URDF_LINKS`]; a tree has one joint
/// fewer than links).
pub const MAX_URDF_JOINTS: usize = 4096;

/// The longest tag name an error message quotes [characters].
const NAME_CHARS: usize = 40;

/// The longest link or joint name a message quotes [characters]: real names are under 40; a
/// longer one is shown cut, so that a message stays a line.
pub(crate) const ELEMENT_NAME_CHARS: usize = 80;

/// The longest parser message an error quotes [characters]: enough for what was wrong and a
/// tag name or two, not a file's content.
pub(crate) const MESSAGE_CHARS: usize = 200;

/// `s` cut to `max` characters and escaped (control characters and quotes shown as escapes),
/// for an error message.
pub(crate) fn snippet(s: &str, max: usize) -> String {
    let mut out: String = s.chars().take(max).flat_map(char::escape_debug).collect();
    if s.chars().nth(max).is_some() {
        out.push('…');
    }
    out
}

fn not_urdf(message: String) -> LoadError {
    LoadError::NotUrdf { message }
}

fn exceeded(limit: DocumentLimit, found: usize, max: usize) -> LoadError {
    LoadError::LimitExceeded {
        limit,
        found: Some(found as u64),
        max: max as u64,
    }
}

/// Where the elements of one `<link>` or `<joint>` are in the file (1-based lines).
#[derive(Clone, Debug, Default)]
pub(crate) struct ElementLines {
    /// The line of the element's start tag.
    pub line: usize,
    /// The lines of the children zerog reads, first occurrences: `"origin"`, `"limit"`,
    /// `"inertial/mass"`, ...
    children: Vec<(&'static str, usize)>,
}

impl ElementLines {
    /// The line of child `path` (see [`KEPT_CHILDREN`]), or of the element itself.
    pub fn of(&self, path: &str) -> usize {
        self.children
            .iter()
            .find(|(p, _)| *p == path)
            .map_or(self.line, |(_, l)| *l)
    }
}

/// The lines of every `<link>` and `<joint>`, by position in the file: the same order as
/// urdf-rs's `Robot::links` and `Robot::joints`.
#[derive(Clone, Debug, Default)]
pub(crate) struct SourceLines {
    pub links: Vec<ElementLines>,
    pub joints: Vec<ElementLines>,
}

/// What [`scan`] gives: the text for urdf-rs, the lines, and what it warns about.
pub(crate) struct Scanned {
    /// The document with only the elements zerog reads.
    pub text: String,
    pub lines: SourceLines,
    pub warnings: Vec<LoadWarning>,
}

/// The children of a `<link>`, a `<joint>` and a link's `<inertial>` that zerog reads, each
/// taken once. Everything else below `<robot>` (visuals, collisions, materials, `<gazebo>`,
/// `<transmission>`, `<calibration>`, `<safety_controller>`, unknown extensions) is cut
/// before urdf-rs parses the text: zerog's model does not use it, and urdf-rs refuses some of
/// it that ROS tools read (a `<texture/>` without a file name, say).
const KEPT_CHILDREN: [(&str, &[&str]); 3] = [
    ("link", &["inertial"]),
    (
        "joint",
        &[
            "origin", "parent", "child", "axis", "limit", "dynamics", "mimic",
        ],
    ),
    ("inertial", &["origin", "mass", "inertia"]),
];

/// `Some(path)` (e.g. `"inertial/mass"`) if `child` under the open elements `parents` (robot
/// excluded, outermost first) is one zerog reads.
fn kept_path(parents: &[&'static str], child: &str) -> Option<&'static str> {
    let parent = parents.last().copied().unwrap_or("robot");
    if parent == "robot" {
        return ["link", "joint"].into_iter().find(|n| *n == child);
    }
    let (_, kept) = KEPT_CHILDREN.iter().find(|(p, _)| *p == parent)?;
    let name = kept.iter().copied().find(|n| *n == child)?;
    Some(match (parents, name) {
        (["link", "inertial"], "origin") => "inertial/origin",
        (["link", "inertial"], "mass") => "inertial/mass",
        (["link", "inertial"], "inertia") => "inertial/inertia",
        (["link", "inertial"], _) => return None,
        _ => name,
    })
}

/// 1-based line numbers of byte offsets met in increasing order, counted once.
struct LineCounter<'t> {
    text: &'t [u8],
    counted_to: usize,
    line: usize,
}

impl LineCounter<'_> {
    fn at(&mut self, offset: usize) -> usize {
        let offset = offset.min(self.text.len());
        if offset > self.counted_to {
            self.line += self.text[self.counted_to..offset]
                .iter()
                .filter(|b| **b == b'\n')
                .count();
            self.counted_to = offset;
        }
        self.line
    }
}

/// The `<link>` or `<joint>` being read, and which of its children were seen.
struct Open {
    kind: &'static str,
    name: String,
    lines: ElementLines,
    /// Every occurrence of each kept child, for the duplicate warnings.
    seen: Vec<(&'static str, Vec<usize>)>,
}

/// Checks `text` against the limits above and that it is exactly one `<robot>` element with
/// nothing but whitespace, comments, processing instructions and a doctype around it; notes
/// the lines of links and joints; and cuts the document down to the elements zerog reads
/// (`KEPT_CHILDREN`).
///
/// A child zerog reads that appears twice (two `<origin>` in a joint, say) is read the way
/// ROS's urdfdom reads it, and so Pinocchio and every ROS tool: urdfdom's parser takes the
/// first child element of each name (`FirstChildElement("origin")` in `parseJoint`) and never
/// looks at the others. The later ones are cut, with a warning naming the element and lines.
pub(crate) fn scan(text: &str) -> Result<Scanned, LoadError> {
    if text.len() > MAX_URDF_BYTES {
        return Err(exceeded(DocumentLimit::Bytes, text.len(), MAX_URDF_BYTES));
    }
    let body = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut reader = Reader::from_str(body);
    let mut lines = LineCounter {
        text: body.as_bytes(),
        counted_to: 0,
        line: 1,
    };
    let (mut depth, mut elements, mut attributes) = (0usize, 0usize, 0usize);
    let (mut links, mut joints) = (0usize, 0usize);
    let mut root_seen = false;
    let mut source = SourceLines::default();
    let mut warnings = Vec::new();
    // The byte ranges cut from the text urdf-rs reads, and the element being cut (its start
    // and its depth) while inside one.
    let mut cut: Vec<Range<usize>> = Vec::new();
    let mut cutting: Option<(usize, usize)> = None;
    // The kept elements open below <robot>, outermost first, and the link or joint among them.
    let mut parents: Vec<&'static str> = Vec::new();
    let mut open: Option<Open> = None;
    loop {
        let before = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|e| {
            not_urdf(format!(
                "malformed XML at byte {} (line {}): {}",
                reader.error_position(),
                lines.at(reader.error_position() as usize),
                snippet(&e.to_string(), MESSAGE_CHARS)
            ))
        })?;
        let after = reader.buffer_position() as usize;
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let is_start = matches!(event, Event::Start(_));
                elements += 1;
                if elements > MAX_URDF_ELEMENTS {
                    return Err(exceeded(
                        DocumentLimit::Elements,
                        elements,
                        MAX_URDF_ELEMENTS,
                    ));
                }
                for attribute in e.attributes().with_checks(false) {
                    attribute.map_err(|err| {
                        not_urdf(format!(
                            "malformed XML attribute in element at byte {} (line {}): {}",
                            reader.buffer_position(),
                            lines.at(before),
                            snippet(&err.to_string(), MESSAGE_CHARS)
                        ))
                    })?;
                    attributes += 1;
                    if attributes > MAX_URDF_ATTRIBUTES {
                        return Err(exceeded(
                            DocumentLimit::Attributes,
                            attributes,
                            MAX_URDF_ATTRIBUTES,
                        ));
                    }
                }
                let name = e.name();
                let name = String::from_utf8_lossy(name.as_ref());
                if depth == 0 {
                    if root_seen {
                        return Err(not_urdf(format!(
                            "a second root element <{}> after </robot>: expected one <robot> document",
                            snippet(&name, NAME_CHARS)
                        )));
                    }
                    if name != "robot" {
                        return Err(not_urdf(format!(
                            "the root element is <{}>, expected <robot>",
                            snippet(&name, NAME_CHARS)
                        )));
                    }
                    root_seen = true;
                } else if depth == 1 {
                    if name == "link" {
                        links += 1;
                        if links > MAX_URDF_LINKS {
                            return Err(exceeded(DocumentLimit::Links, links, MAX_URDF_LINKS));
                        }
                    } else if name == "joint" {
                        joints += 1;
                        if joints > MAX_URDF_JOINTS {
                            return Err(exceeded(DocumentLimit::Joints, joints, MAX_URDF_JOINTS));
                        }
                    }
                }
                if depth > 0 && cutting.is_none() && parents.len() + 1 == depth {
                    match kept_path(&parents, &name) {
                        Some(kind @ ("link" | "joint")) => {
                            let element_name = e
                                .try_get_attribute("name")
                                .ok()
                                .flatten()
                                .and_then(|a| a.decode_and_unescape_value(reader.decoder()).ok())
                                .map(|v| v.into_owned())
                                .unwrap_or_default();
                            let opened = Open {
                                kind,
                                name: element_name,
                                lines: ElementLines {
                                    line: lines.at(before),
                                    children: Vec::new(),
                                },
                                seen: Vec::new(),
                            };
                            if is_start {
                                parents.push(kind);
                                open = Some(opened);
                            } else {
                                finish(opened, &mut source, &mut warnings);
                            }
                        }
                        Some(path) => {
                            let line = lines.at(before);
                            let first = match open.as_mut() {
                                Some(o) => match o.seen.iter_mut().find(|(p, _)| *p == path) {
                                    Some((_, at)) => {
                                        at.push(line);
                                        false
                                    }
                                    None => {
                                        o.seen.push((path, std::vec![line]));
                                        o.lines.children.push((path, line));
                                        true
                                    }
                                },
                                None => true,
                            };
                            if !first {
                                if is_start {
                                    cutting = Some((before, depth));
                                } else {
                                    cut.push(before..after);
                                }
                            } else if is_start {
                                parents.push(if path == "inertial" {
                                    "inertial"
                                } else {
                                    "kept"
                                });
                            }
                        }
                        None if is_start => cutting = Some((before, depth)),
                        None => cut.push(before..after),
                    }
                }
                if is_start {
                    depth += 1;
                    if depth > MAX_URDF_DEPTH {
                        return Err(exceeded(DocumentLimit::Depth, depth, MAX_URDF_DEPTH));
                    }
                }
            }
            Event::End(_) => {
                depth = depth.saturating_sub(1);
                match cutting {
                    Some((from, at)) if at == depth => {
                        cut.push(from..after);
                        cutting = None;
                    }
                    Some(_) => {}
                    None if depth >= 1 && parents.len() == depth => {
                        if parents.pop().is_some_and(|k| k == "link" || k == "joint")
                            && let Some(o) = open.take()
                        {
                            finish(o, &mut source, &mut warnings);
                        }
                    }
                    None => {}
                }
            }
            Event::Text(ref t) if depth == 0 && !t.iter().all(u8::is_ascii_whitespace) => {
                let what = if root_seen { "after" } else { "before" };
                return Err(not_urdf(format!(
                    "text {what} the root element at byte {} (line {}): expected an XML document with one <robot> element",
                    before,
                    lines.at(before)
                )));
            }
            Event::CData(_) | Event::GeneralRef(_) if depth == 0 => {
                return Err(not_urdf(
                    "text outside the root element: expected an XML document with one <robot> element"
                        .into(),
                ));
            }
            // URDFs carry none, and XML parsers disagree on where one ends (quick-xml skips
            // quoted text in it, urdf-rs's parser stops at the first '>'), so what this scan
            // checks and what urdf-rs builds could be different documents.
            Event::DocType(_) => {
                return Err(not_urdf(format!(
                    "a <!DOCTYPE> declaration at byte {} (line {}): expected a URDF without one",
                    reader.buffer_position(),
                    lines.at(before)
                )));
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if !root_seen {
        return Err(not_urdf("no <robot> element".into()));
    }
    if depth != 0 {
        return Err(not_urdf(format!(
            "the document ends inside {depth} unclosed element(s)"
        )));
    }
    let text = if cut.is_empty() {
        body.to_string()
    } else {
        let mut kept = String::with_capacity(body.len());
        let mut from = 0;
        for range in &cut {
            kept.push_str(&body[from..range.start]);
            from = range.end;
        }
        kept.push_str(&body[from..]);
        kept
    };
    Ok(Scanned {
        text,
        lines: source,
        warnings,
    })
}

/// Files a finished `<link>` or `<joint>`: its lines, and a warning for each child zerog reads
/// that appeared more than once.
fn finish(o: Open, source: &mut SourceLines, warnings: &mut Vec<LoadWarning>) {
    for (path, at) in o.seen {
        if at.len() > 1 {
            warnings.push(LoadWarning::DuplicateElement {
                owner: o.kind,
                name: o.name.clone(),
                line: o.lines.line,
                element: path,
                lines: at,
            });
        }
    }
    match o.kind {
        "link" => source.links.push(o.lines),
        _ => source.joints.push(o.lines),
    }
}

/// urdf-rs's `message` for the document it refused, with the link or joint it failed in named.
/// Its parser does not say where it failed, so each `<link>` and `<joint>` of the text it was
/// given is parsed alone (inside a `<robot>` with the document's own attributes, which set the
/// URDF version) until one fails; this runs only on the error path.
pub(crate) fn locate_parse_error(scanned: &Scanned, message: &str) -> String {
    let message = snippet(message, MESSAGE_CHARS);
    match first_refused_element(scanned) {
        Some((kind, name, line)) => format!(
            "{kind} \"{}\" (line {line}): {message}",
            snippet(&name, ELEMENT_NAME_CHARS)
        ),
        None => message,
    }
}

/// The first `<link>` or `<joint>` urdf-rs refuses on its own: kind, name and line.
fn first_refused_element(scanned: &Scanned) -> Option<(&'static str, String, usize)> {
    let text = scanned.text.as_str();
    let mut reader = Reader::from_str(text);
    let mut depth = 0usize;
    let mut robot_tag = "";
    let (mut links, mut joints) = (0usize, 0usize);
    let mut current: Option<(&'static str, String, usize, usize)> = None;
    loop {
        let before = reader.buffer_position() as usize;
        let event = reader.read_event().ok()?;
        let after = reader.buffer_position() as usize;
        let element = match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let is_start = matches!(event, Event::Start(_));
                if depth == 0 && is_start {
                    robot_tag = &text[before..after];
                } else if depth == 1 {
                    let kind = match e.name().as_ref() {
                        b"link" => "link",
                        b"joint" => "joint",
                        _ => "",
                    };
                    if !kind.is_empty() {
                        let index = if kind == "link" {
                            &mut links
                        } else {
                            &mut joints
                        };
                        let name = e
                            .try_get_attribute("name")
                            .ok()
                            .flatten()
                            .and_then(|a| a.decode_and_unescape_value(reader.decoder()).ok())
                            .map(|v| v.into_owned())
                            .unwrap_or_default();
                        current = Some((kind, name, *index, before));
                        *index += 1;
                    }
                }
                if is_start {
                    depth += 1;
                    None
                } else if depth == 1 {
                    current.take().map(|c| (c, after))
                } else {
                    None
                }
            }
            Event::End(_) => {
                depth = depth.saturating_sub(1);
                if depth == 1 {
                    current.take().map(|c| (c, after))
                } else {
                    None
                }
            }
            Event::Eof => return None,
            _ => None,
        };
        if let Some(((kind, name, index, start), end)) = element {
            let alone = format!("{robot_tag}{}</robot>", &text[start..end]);
            if urdf_rs::read_from_string(&alone).is_err() {
                let lines = match kind {
                    "link" => &scanned.lines.links,
                    _ => &scanned.lines.joints,
                };
                return Some((kind, name, lines.get(index).map_or(0, |l| l.line)));
            }
        }
    }
}
