//! Reading the files a user names as hostile input. Only regular files are
//! read: a FIFO, a device or a directory is refused before anything can
//! block on it (the file is opened non-blocking and checked on its open
//! handle, so it cannot be swapped in between). No file is read past a
//! limit, so `/dev/zero` or a file of many gigabytes stops with an error
//! instead of filling memory.
//!
//! ```
//! use lanterna::files::{read_bounded, FileError};
//!
//! let err = read_bounded(std::path::Path::new("/dev/zero"), 1 << 20).unwrap_err();
//! assert!(matches!(err, FileError::NotRegular { .. }), "{err}");
//! assert!(err.to_string().starts_with("/dev/zero: "));
//! ```

use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The most bytes an input file may hold unless a caller says otherwise:
/// 1 GiB.
pub const DEFAULT_FILE_LIMIT: u64 = 1 << 30;

/// Why an input file was not read.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// A FIFO, a device, a socket or a directory where a file was expected.
    #[error(
        "{}: is a {what}, not a regular file: give the path of a file",
        path.display()
    )]
    NotRegular {
        /// The path given.
        path: PathBuf,
        /// What it is.
        what: &'static str,
    },
    /// The file holds more than the limit.
    #[error(
        "{}: holds more than the limit of {limit} bytes ({size} bytes): is it the file you \
         meant? (the limit can be raised where the file is loaded)",
        path.display()
    )]
    TooLarge {
        /// The path given.
        path: PathBuf,
        /// Its size.
        size: u64,
        /// The limit.
        limit: u64,
    },
    /// The file could not be opened or read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The path given.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
}

impl FileError {
    /// The message without the leading path, for an error of a caller
    /// that names the file itself.
    pub fn reason(&self) -> String {
        let text = self.to_string();
        let prefix = format!("{}: ", self.path().display());
        text.strip_prefix(&prefix)
            .map(str::to_string)
            .unwrap_or(text)
    }

    /// The path the error is about.
    pub fn path(&self) -> &Path {
        match self {
            FileError::NotRegular { path, .. }
            | FileError::TooLarge { path, .. }
            | FileError::Io { path, .. } => path,
        }
    }
}

/// What a file that is not regular is, in words.
fn kind_of(meta: &std::fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return "directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "FIFO";
        }
        if t.is_char_device() {
            return "character device";
        }
        if t.is_block_device() {
            return "block device";
        }
        if t.is_socket() {
            return "socket";
        }
    }
    "special file"
}

/// Opens `path` if it is a regular file (symbolic links followed) and
/// returns it with its size. Nothing is read; a FIFO is never waited on.
pub fn open_regular(path: &Path) -> Result<(File, u64), FileError> {
    open_checked(path, true)
}

/// Opens `path`, following a symbolic link only when `follow`.
fn open_checked(path: &Path, follow: bool) -> Result<(File, u64), FileError> {
    let io = |source| FileError::Io {
        path: path.to_path_buf(),
        source,
    };
    // Refused before opening where the path says so already...
    let meta = if follow {
        std::fs::metadata(path)
    } else {
        std::fs::symlink_metadata(path)
    }
    .map_err(io)?;
    if meta.file_type().is_symlink() {
        return Err(FileError::NotRegular {
            path: path.to_path_buf(),
            what: "symbolic link",
        });
    }
    if !meta.is_file() {
        return Err(FileError::NotRegular {
            path: path.to_path_buf(),
            what: kind_of(&meta),
        });
    }
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::fs::OpenOptionsExt;
        // O_NONBLOCK: a FIFO swapped in after the check does not block
        // the open (it is refused below); O_NOFOLLOW: nor is a link
        // swapped in followed, when links are not to be.
        options.custom_flags(if follow { 0o4000 } else { 0o4000 | 0o400000 });
    }
    let file = options.open(path).map_err(io)?;
    // ...and checked again on the handle actually opened.
    let meta = file.metadata().map_err(io)?;
    if !meta.is_file() {
        return Err(FileError::NotRegular {
            path: path.to_path_buf(),
            what: kind_of(&meta),
        });
    }
    Ok((file, meta.len()))
}

/// The bytes of the regular file `path`, at most `limit` of them: a
/// larger file is a [`FileError::TooLarge`] (also one that grows past the
/// limit while it is read).
pub fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, FileError> {
    read_opened(path, open_regular(path)?, limit)
}

/// [`read_bounded`], refusing a symbolic link instead of following it:
/// for files a program also writes (caches), which a link could point
/// anywhere.
pub fn read_bounded_nofollow(path: &Path, limit: u64) -> Result<Vec<u8>, FileError> {
    read_opened(path, open_checked(path, false)?, limit)
}

fn read_opened(path: &Path, (file, size): (File, u64), limit: u64) -> Result<Vec<u8>, FileError> {
    if size > limit {
        return Err(FileError::TooLarge {
            path: path.to_path_buf(),
            size,
            limit,
        });
    }
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|source| FileError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    if bytes.len() as u64 > limit {
        return Err(FileError::TooLarge {
            path: path.to_path_buf(),
            size: bytes.len() as u64,
            limit,
        });
    }
    Ok(bytes)
}

/// The text of the regular file `path` (UTF-8), at most `limit` bytes.
pub fn read_text_bounded(path: &Path, limit: u64) -> Result<String, FileError> {
    let bytes = read_bounded(path, limit)?;
    String::from_utf8(bytes).map_err(|e| FileError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, e.utf8_error()),
    })
}
