//! The checks a URDF text passes before urdf-rs parses it: its size, its XML nesting depth, its
//! numbers of elements, attributes, `<link>`s and `<joint>`s, and that it is one `<robot>` document.
//!
//! urdf-rs builds its element tree recursively (RustyXML, then serde-xml-rs again), so a deeply
//! nested document overflows the stack, which no error handling can catch, and a huge one takes
//! minutes before anything is said. This scan runs first: one linear pass with quick-xml's pull
//! reader (the reader urdf-rs itself depends on, so no new parser), which keeps no tree and
//! recurses nowhere; it handles comments, CDATA, processing instructions and doctypes as XML
//! defines them.

extern crate std;
use std::format;
use std::string::{String, ToString};

use quick_xml::events::Event;
use quick_xml::reader::Reader;

use crate::load_error::{DocumentLimit, LoadError};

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

/// Checks `text` against the limits above and that it is exactly one `<robot>` element with
/// nothing but whitespace, comments, processing instructions and a doctype around it.
pub(crate) fn scan(text: &str) -> Result<(), LoadError> {
    if text.len() > MAX_URDF_BYTES {
        return Err(exceeded(DocumentLimit::Bytes, text.len(), MAX_URDF_BYTES));
    }
    let body = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut reader = Reader::from_str(body);
    let (mut depth, mut elements, mut attributes) = (0usize, 0usize, 0usize);
    let (mut links, mut joints) = (0usize, 0usize);
    let mut root_seen = false;
    loop {
        let event = reader.read_event().map_err(|e| {
            not_urdf(format!(
                "malformed XML at byte {}: {}",
                reader.error_position(),
                snippet(&e.to_string(), MESSAGE_CHARS)
            ))
        })?;
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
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
                            "malformed XML attribute in element at byte {}: {}",
                            reader.buffer_position(),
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
                if matches!(event, Event::Start(_)) {
                    depth += 1;
                    if depth > MAX_URDF_DEPTH {
                        return Err(exceeded(DocumentLimit::Depth, depth, MAX_URDF_DEPTH));
                    }
                }
            }
            Event::End(_) => depth = depth.saturating_sub(1),
            Event::Text(ref t) if depth == 0 && !t.iter().all(u8::is_ascii_whitespace) => {
                let what = if root_seen { "after" } else { "before" };
                return Err(not_urdf(format!(
                    "text {what} the root element at byte {}: expected an XML document with one <robot> element",
                    reader.buffer_position() - t.len() as u64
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
                    "a <!DOCTYPE> declaration at byte {}: expected a URDF without one",
                    reader.buffer_position()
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
    Ok(())
}
