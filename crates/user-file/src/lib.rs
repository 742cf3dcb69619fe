//! Reading the files a user hands zerog (a URDF, an experiment record): one place that knows
//! how a path given by a person can go wrong before its first byte is parsed.
//!
//! Only a regular file is read. A FIFO would block the reader until some writer comes, a
//! device such as `/dev/zero` never ends, a directory is no file at all: each is refused by
//! what it is, checked on the path before opening and again on the opened file (the path
//! may have been replaced in between). The open itself does not block (`O_NONBLOCK`, which a
//! regular file ignores), and the read stops one byte past the caller's bound, since the size a
//! file reports can be wrong (`/proc` reports 0).

use std::fs::{FileType, Metadata, OpenOptions};
use std::io::Read;
use std::path::Path;

/// Why a user's file was not read.
#[derive(Debug)]
pub enum UserFileError {
    /// The path is not a regular file; `kind` says what it is ("a directory", "a FIFO (named
    /// pipe)", ...).
    NotAFile { kind: &'static str },
    /// The file holds more than the bound; `found` is its size when it says so.
    TooLarge { found: Option<u64>, max: u64 },
    /// The operating system refused to open or read it.
    Io(std::io::Error),
}

/// What a file of type `file_type` is, in words, when it is not a regular file; `None` for a
/// regular file.
pub fn non_regular_kind(file_type: FileType) -> Option<&'static str> {
    if file_type.is_file() {
        return None;
    }
    if file_type.is_dir() {
        return Some("a directory");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_fifo() {
            return Some("a FIFO (named pipe)");
        }
        if file_type.is_char_device() {
            return Some("a character device");
        }
        if file_type.is_block_device() {
            return Some("a block device");
        }
        if file_type.is_socket() {
            return Some("a socket");
        }
    }
    Some("not a regular file")
}

/// Refuses a path that exists and is not a regular file (a writer checks this before it
/// creates its file: opening a FIFO for writing waits for a reader). A path that does not
/// exist passes: creating it is the writer's business.
pub fn refuse_non_regular(path: &Path) -> Result<(), UserFileError> {
    match std::fs::metadata(path) {
        Ok(meta) => check(&meta, u64::MAX),
        Err(_) => Ok(()),
    }
}

fn check(meta: &Metadata, max_bytes: u64) -> Result<(), UserFileError> {
    if let Some(kind) = non_regular_kind(meta.file_type()) {
        return Err(UserFileError::NotAFile { kind });
    }
    if meta.len() > max_bytes {
        return Err(UserFileError::TooLarge {
            found: Some(meta.len()),
            max: max_bytes,
        });
    }
    Ok(())
}

/// The bytes of the regular file at `path`, at most `max_bytes` of them (more is
/// [`UserFileError::TooLarge`]). Memory for the file is reserved fallibly: a file larger than
/// the memory is an error, not an abort.
pub fn read_regular_file(path: &Path, max_bytes: u64) -> Result<Vec<u8>, UserFileError> {
    check(
        &std::fs::metadata(path).map_err(UserFileError::Io)?,
        max_bytes,
    )?;
    let mut open = OpenOptions::new();
    open.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        open.custom_flags(libc::O_NONBLOCK);
    }
    let file = open.open(path).map_err(UserFileError::Io)?;
    let meta = file.metadata().map_err(UserFileError::Io)?;
    check(&meta, max_bytes)?;
    let mut bytes = Vec::new();
    bytes
        .try_reserve_exact(usize::try_from(meta.len()).unwrap_or(usize::MAX))
        .map_err(|_| {
            UserFileError::Io(std::io::Error::new(
                std::io::ErrorKind::OutOfMemory,
                format!("a file of {} bytes does not fit in memory", meta.len()),
            ))
        })?;
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(UserFileError::Io)?;
    if bytes.len() as u64 > max_bytes {
        return Err(UserFileError::TooLarge {
            found: None,
            max: max_bytes,
        });
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_regular_file_is_read_and_a_bound_is_kept() {
        let dir = std::env::temp_dir().join(format!("zerog-user-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("f.txt");
        std::fs::write(&path, b"0123456789").unwrap();
        assert_eq!(read_regular_file(&path, 10).unwrap(), b"0123456789");
        assert!(matches!(
            read_regular_file(&path, 9),
            Err(UserFileError::TooLarge {
                found: Some(10),
                max: 9
            })
        ));
        assert!(matches!(
            read_regular_file(&dir, 10),
            Err(UserFileError::NotAFile {
                kind: "a directory"
            })
        ));
        assert!(refuse_non_regular(&dir).is_err());
        assert!(refuse_non_regular(&dir.join("missing")).is_ok());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn devices_are_refused_by_what_they_are() {
        assert!(matches!(
            read_regular_file(Path::new("/dev/zero"), 1 << 20),
            Err(UserFileError::NotAFile {
                kind: "a character device"
            })
        ));
    }
}
