//! What can go wrong writing or reading a record, as typed errors that name the file, the
//! channel or the field and say what was expected.

/// A record that cannot be written or read.
#[derive(Clone, Debug, PartialEq)]
pub enum RecordError {
    /// The file does not exist.
    FileNotFound {
        /// The path as given.
        path: String,
    },
    /// The file could not be created, written or read.
    Io {
        /// The path as given.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The path names something other than a regular file: a directory, a FIFO, a device.
    NotAFile {
        /// The path as given.
        path: String,
        /// What it is, e.g. `a directory`.
        kind: &'static str,
    },
    /// The file does not start with the MCAP magic bytes.
    NotMcap {
        /// The path as given.
        path: String,
    },
    /// The MCAP structure is damaged (a bad CRC, a record that does not parse) before its end:
    /// not a file cut short, which reads up to its last complete chunk. A read that accepts
    /// gaps returns the record with its [`damage`](crate::Record::damage) listed instead.
    Corrupt {
        /// The path as given.
        path: String,
        /// The MCAP library's message.
        message: String,
    },
    /// A channel the reader needs is not in the file.
    MissingChannel {
        /// The topic, e.g. `/joint_state`.
        topic: String,
    },
    /// A zerog topic whose schema or encoding this version does not know.
    UnknownSchema {
        /// The topic.
        topic: String,
        /// What the file has: schema name, schema encoding and message encoding.
        found: String,
        /// What this version reads.
        expected: String,
    },
    /// The record's format version is not one this version reads.
    UnsupportedFormat {
        /// The `format` field of the metadata.
        found: String,
        /// The format this version reads.
        expected: &'static str,
    },
    /// A message that does not parse or does not match its schema.
    BadMessage {
        /// The topic.
        topic: String,
        /// The message's position on its channel (0-based).
        index: usize,
        /// What is wrong.
        message: String,
    },
    /// A signal with the wrong number of joints.
    WrongLength {
        /// The signal, e.g. `/joint_state q` or `qd`.
        what: String,
        /// The number of joints of the record.
        expected: usize,
        /// The length found.
        found: usize,
    },
    /// A value given to the writer that it cannot record.
    InvalidArgument {
        /// The argument.
        what: String,
        /// What was expected.
        expected: String,
    },
    /// A CSV file that is not a zerog record table.
    Csv {
        /// The path as given.
        path: String,
        /// The line (1-based; the header is line 1).
        line: usize,
        /// What is wrong.
        message: String,
    },
}

impl core::fmt::Display for RecordError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RecordError::FileNotFound { path } => write!(f, "no such record file: {path:?}"),
            RecordError::Io { path, message } => write!(f, "{path:?}: {message}"),
            RecordError::NotAFile { path, kind } => write!(
                f,
                "{path:?} is {kind}, not a record file (expected a regular file)"
            ),
            RecordError::NotMcap { path } => write!(
                f,
                "{path:?} is not an MCAP file (expected the MCAP magic bytes at its start)"
            ),
            RecordError::Corrupt { path, message } => write!(
                f,
                "{path:?} is a damaged MCAP file: {message} (a file cut short by a crash reads up to its last complete chunk; this one is damaged before its end)"
            ),
            RecordError::MissingChannel { topic } => {
                write!(f, "the record has no {topic} channel")
            }
            RecordError::UnknownSchema {
                topic,
                found,
                expected,
            } => write!(
                f,
                "channel {topic}: unknown schema {found}, expected {expected}"
            ),
            RecordError::UnsupportedFormat { found, expected } => write!(
                f,
                "record format {found} is not supported: expected {expected:?}"
            ),
            RecordError::BadMessage {
                topic,
                index,
                message,
            } => write!(f, "channel {topic}, message {index}: {message}"),
            RecordError::WrongLength {
                what,
                expected,
                found,
            } => write!(
                f,
                "{what} has {found} values, expected {expected} (one per joint)"
            ),
            RecordError::InvalidArgument { what, expected } => {
                write!(f, "{what}: expected {expected}")
            }
            RecordError::Csv {
                path,
                line,
                message,
            } => write!(f, "{path:?} line {line}: {message}"),
        }
    }
}

impl std::error::Error for RecordError {}

/// `text` from a file, as a short escaped snippet: what an error may quote of a file's content.
pub(crate) fn snippet(text: &str) -> String {
    const MAX: usize = 60;
    let escaped: String = text
        .chars()
        .take(MAX)
        .flat_map(char::escape_debug)
        .collect();
    if text.chars().nth(MAX).is_some() {
        format!("\"{escaped}…\"")
    } else {
        format!("\"{escaped}\"")
    }
}

impl RecordError {
    /// The error of an I/O operation on `path`, keeping "not found" apart (Python raises
    /// FileNotFoundError for it).
    pub(crate) fn io(path: &std::path::Path, e: &std::io::Error) -> Self {
        let path = path.display().to_string();
        if e.kind() == std::io::ErrorKind::NotFound {
            RecordError::FileNotFound { path }
        } else {
            RecordError::Io {
                path,
                message: e.to_string(),
            }
        }
    }
}
