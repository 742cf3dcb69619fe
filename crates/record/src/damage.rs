//! What a record read could not read: each damaged or skipped part of the file, where it is and
//! the time span the lost samples lie in, so no gap passes for a complete run.

use crate::mcap_scan::{Gap, RawMessage};

/// A part of a record file that was damaged or skipped.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DamagedSpan {
    /// What was wrong, e.g. `damaged chunk: chunk CRC mismatch (…)`.
    pub reason: String,
    /// Byte range `[start, end)` of the file, when the damage is at a known place.
    pub bytes: Option<(u64, u64)>,
    /// The lost samples lie at or after this time [ns since `t = 0`]; `None`: from the start,
    /// or unknown when `end_ns` is `None` too.
    pub start_ns: Option<u64>,
    /// The lost samples lie at or before this time [ns]; `None`: up to the end.
    pub end_ns: Option<u64>,
}

impl DamagedSpan {
    /// The span of `gap`: the times the CRC-checked summary states for its chunks, or else the
    /// times of the messages read just before and just after it. `start_ns` is the run's t = 0
    /// as a log time.
    pub(crate) fn from_gap(gap: Gap, messages: &[RawMessage], start_ns: u64) -> Self {
        let record_time = |t: u64| t.saturating_sub(start_ns);
        let (start, end) = match (gap.stated_times, gap.at) {
            (Some((first, last)), _) => (Some(first), Some(last)),
            (None, Some(at)) => (
                at.checked_sub(1)
                    .and_then(|k| messages.get(k))
                    .map(|m| m.log_time),
                messages.get(at).map(|m| m.log_time),
            ),
            (None, None) => (None, None),
        };
        Self {
            reason: gap.reason,
            bytes: gap.bytes,
            start_ns: start.map(record_time),
            end_ns: end.map(record_time),
        }
    }
}

impl core::fmt::Display for DamagedSpan {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        if let Some((start, end)) = self.bytes {
            write!(f, "bytes {start}..{end}: ")?;
        }
        write!(f, "{}", self.reason)?;
        let s = |t: u64| t as f64 * 1e-9;
        match (self.start_ns, self.end_ns) {
            (Some(a), Some(b)) => write!(
                f,
                "; samples lost between t = {:.6} s and {:.6} s",
                s(a),
                s(b)
            ),
            (None, Some(b)) => write!(f, "; samples lost before t = {:.6} s", s(b)),
            (Some(a), None) => write!(f, "; samples lost after t = {:.6} s", s(a)),
            (None, None) => Ok(()),
        }
    }
}

/// How many spans [`describe`] spells out: a crafted file can hold millions, and the line is
/// for a person.
const DESCRIBED_SPANS: usize = 20;

/// The damage of a record as one line: how many spans, then each of the first
/// [`DESCRIBED_SPANS`] (the rest are in the record's damage list).
pub fn describe(damage: &[DamagedSpan]) -> String {
    let spans: Vec<String> = damage
        .iter()
        .take(DESCRIBED_SPANS)
        .map(|d| d.to_string())
        .collect();
    let more = damage.len().saturating_sub(DESCRIBED_SPANS);
    format!(
        "{} damaged or skipped part{}: {}{}",
        damage.len(),
        if damage.len() == 1 { "" } else { "s" },
        spans.join("; "),
        if more > 0 {
            format!("; and {more} more")
        } else {
            String::new()
        }
    )
}
