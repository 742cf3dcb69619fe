//! A record as one CSV table, for spreadsheets, pandas and tools that want rows: one row per
//! joint-state sample, columns `t_ns, t, q_1..q_n, qd_1.., tau_1..`, then, when the run has
//! them, `q_desired_*, qd_desired_*, qdd_desired_*` and `tau_command_*, tau_feedforward_*,
//! tau_feedback_*, tau_switching_*, saturated_*, rate_limited_*` (joints 1-based). The
//! reference and command must be sampled with the joint state (as a controller run is).
//! Metadata and controller status stay in the MCAP file; a CSV read back gets placeholder
//! metadata. Numbers are written in their shortest exact form, NaN as `NaN`. Read through the
//! one CSV reader (`csv_reader`).

use std::fmt::Write as _;
use std::path::Path;

use crate::error::RecordError;
use crate::metadata::RunMetadata;
use crate::record::{CommandLog, JointStateLog, Record, ReferenceLog};

/// The numeric signals of each optional group, in column order.
const REFERENCE_COLUMNS: [&str; 3] = ["q_desired", "qd_desired", "qdd_desired"];
const COMMAND_COLUMNS: [&str; 4] = [
    "tau_command",
    "tau_feedforward",
    "tau_feedback",
    "tau_switching",
];
const FLAG_COLUMNS: [&str; 2] = ["saturated", "rate_limited"];

/// Writes the record's joint state (and reference and command, if any) as CSV.
pub fn write_csv(path: impl AsRef<Path>, record: &Record) -> Result<(), RecordError> {
    let path = path.as_ref();
    record.validate()?;
    let n = record.dof();
    let js = &record.joint_state;
    let same_times = |what: &str, times: &[u64]| {
        if times == js.time_ns.as_slice() {
            Ok(())
        } else {
            Err(RecordError::InvalidArgument {
                what: format!("{what} times"),
                expected: "the joint state's times (one CSV row per sample)".into(),
            })
        }
    };
    if let Some(r) = &record.reference {
        same_times("reference", &r.time_ns)?;
    }
    if let Some(c) = &record.command {
        same_times("command", &c.time_ns)?;
    }
    let mut header = vec!["t_ns".to_string(), "t".to_string()];
    let mut group = |name: &str| header.extend((1..=n).map(|j| format!("{name}_{j}")));
    ["q", "qd", "tau"].iter().for_each(|g| group(g));
    if record.reference.is_some() {
        REFERENCE_COLUMNS.iter().for_each(|g| group(g));
    }
    if record.command.is_some() {
        COMMAND_COLUMNS
            .iter()
            .chain(&FLAG_COLUMNS)
            .for_each(|g| group(g));
    }
    let mut text = header.join(",");
    text.push('\n');
    for (k, &t) in js.time_ns.iter().enumerate() {
        let row = k * n..(k + 1) * n;
        let _ = write!(text, "{t},{}", t as f64 * 1e-9);
        let mut numbers = |v: &[f64]| {
            for x in v {
                let _ = write!(text, ",{x}");
            }
        };
        for v in [&js.q, &js.qd, &js.tau] {
            numbers(&v[row.clone()]);
        }
        if let Some(r) = &record.reference {
            for v in [&r.q, &r.qd, &r.qdd] {
                numbers(&v[row.clone()]);
            }
        }
        if let Some(c) = &record.command {
            for v in [&c.tau, &c.feedforward, &c.feedback, &c.switching] {
                numbers(&v[row.clone()]);
            }
            for v in [&c.saturated, &c.rate_limited] {
                for &b in &v[row.clone()] {
                    text.push_str(if b { ",1" } else { ",0" });
                }
            }
        }
        text.push('\n');
    }
    std::fs::write(path, text).map_err(|e| RecordError::io(path, &e))
}

/// Reads a CSV table written by [`write_csv`] (or made to its layout by hand: `t_ns` or `t`,
/// `q_*` and `qd_*` are required, `tau_*` is NaN when absent).
pub fn read_csv(path: impl AsRef<Path>) -> Result<Record, RecordError> {
    let path = path.as_ref();
    let text = crate::csv_reader::read_text(path)?;
    let name = path.display().to_string();
    let error = |line: usize, message: String| RecordError::Csv {
        path: name.clone(),
        line,
        message,
    };
    let mut rows: Vec<(usize, ::csv::StringRecord)> = Vec::new();
    crate::csv_reader::for_each_row(&text, &name, |line, fields| {
        rows.push((line, fields.clone()));
        Ok(())
    })?;
    drop(text);
    let mut lines = rows.into_iter();
    let (_, header) = lines
        .next()
        .ok_or_else(|| error(1, "empty file: expected a header row".into()))?;
    let columns: Vec<&str> = header.iter().collect();
    let find = |c: &str| columns.iter().position(|h| *h == c);
    let group = |g: &str| -> Vec<usize> {
        (1..)
            .map_while(|j| find(&format!("{g}_{j}")))
            .collect::<Vec<_>>()
    };
    let q = group("q");
    let n = q.len();
    if n == 0 {
        return Err(error(1, "no q_1 column: expected q_1..q_n".into()));
    }
    // A group is either absent or has one column per joint.
    let sized = |g: &str, required: bool| -> Result<Option<Vec<usize>>, RecordError> {
        let cols = group(g);
        match cols.len() {
            0 if !required => Ok(None),
            len if len == n => Ok(Some(cols)),
            len => Err(error(
                1,
                format!("{len} {g}_* columns, expected {n} (as many as q_*)"),
            )),
        }
    };
    let qd = sized("qd", true)?.unwrap_or_default();
    let tau = sized("tau", false)?;
    let reference: Option<Vec<Vec<usize>>> = REFERENCE_COLUMNS
        .iter()
        .map(|g| sized(g, false))
        .collect::<Result<Option<Vec<_>>, _>>()?;
    let command: Option<Vec<Vec<usize>>> = COMMAND_COLUMNS
        .iter()
        .chain(&FLAG_COLUMNS)
        .map(|g| sized(g, false))
        .collect::<Result<Option<Vec<_>>, _>>()?;
    let (time_ns_col, t_col) = (find("t_ns"), find("t"));
    if time_ns_col.is_none() && t_col.is_none() {
        return Err(error(1, "no time column: expected t_ns or t".into()));
    }

    let joint_names = (1..=n).map(|j| format!("joint_{j}")).collect();
    let mut record = Record::new(RunMetadata {
        start_time_ns: 0,
        ..RunMetadata::new("unknown (read from CSV)", joint_names)
    });
    let mut js = JointStateLog::default();
    let mut r = ReferenceLog::default();
    let mut c = CommandLog::default();
    for (line_no, line) in lines {
        let cells: Vec<&str> = line.iter().collect();
        if cells.len() != columns.len() {
            return Err(error(
                line_no,
                format!(
                    "{} cells, expected {} (as many as the header)",
                    cells.len(),
                    columns.len()
                ),
            ));
        }
        let number = |col: usize| -> Result<f64, RecordError> {
            let cell = cells[col];
            if cell.is_empty() {
                return Ok(f64::NAN);
            }
            cell.parse::<f64>().map_err(|_| {
                error(
                    line_no,
                    format!("column {:?}: {cell:?} is not a number", columns[col]),
                )
            })
        };
        let t = match time_ns_col {
            Some(col) => cells[col].parse::<u64>().map_err(|_| {
                error(
                    line_no,
                    format!("t_ns: {:?} is not a whole number of ns >= 0", cells[col]),
                )
            })?,
            None => {
                let t = number(t_col.expect("checked above"))?;
                if !(t >= 0.0 && t.is_finite()) {
                    return Err(error(line_no, format!("t: {t} is not a finite time >= 0")));
                }
                (t * 1e9).round() as u64
            }
        };
        if js.time_ns.last().is_some_and(|&last| t <= last) {
            return Err(error(line_no, format!("time {t} ns does not increase")));
        }
        let take = |cols: &[usize], out: &mut Vec<f64>| -> Result<(), RecordError> {
            for &col in cols {
                out.push(number(col)?);
            }
            Ok(())
        };
        js.time_ns.push(t);
        take(&q, &mut js.q)?;
        take(&qd, &mut js.qd)?;
        match &tau {
            Some(cols) => take(cols, &mut js.tau)?,
            None => js.tau.extend(std::iter::repeat_n(f64::NAN, n)),
        }
        if let Some(groups) = &reference {
            r.time_ns.push(t);
            for (cols, out) in groups.iter().zip([&mut r.q, &mut r.qd, &mut r.qdd]) {
                take(cols, out)?;
            }
        }
        if let Some(groups) = &command {
            c.time_ns.push(t);
            let numeric = [
                &mut c.tau,
                &mut c.feedforward,
                &mut c.feedback,
                &mut c.switching,
            ];
            for (cols, out) in groups.iter().zip(numeric) {
                take(cols, out)?;
            }
            for (cols, out) in groups[4..]
                .iter()
                .zip([&mut c.saturated, &mut c.rate_limited])
            {
                for &col in cols {
                    out.push(match cells[col] {
                        "1" | "true" | "True" => true,
                        "0" | "false" | "False" | "" => false,
                        other => {
                            return Err(error(
                                line_no,
                                format!("column {:?}: {other:?} is not 0 or 1", columns[col]),
                            ));
                        }
                    });
                }
            }
        }
    }
    record.joint_state = js;
    record.reference = reference.map(|_| r);
    record.command = command.map(|_| c);
    Ok(record)
}
