//! The one error type of raster-io: what went wrong, in which file, and on which line.

use std::fmt;
use std::path::{Path, PathBuf};

/// What kind of failure an [`IoError`] is, for callers that treat some apart (retry
/// elsewhere when a file is not found, tell the user to fix a line on a syntax error).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum IoErrorKind {
    /// The file, or a file it names (a mesh, an `mtllib`), does not exist.
    NotFound,
    /// The operating system refused access.
    PermissionDenied,
    /// The contents are malformed: not UTF-8, a TOML, OBJ, MTL or solution parse error, a
    /// bad number; [`IoError::line`] says where when it is known.
    Syntax,
    /// Well formed, but asking for something not supported: a file type, an image layout, a
    /// format variant.
    Unsupported,
    /// Over a cap: the input size ([`crate::MAX_INPUT_BYTES`]), a value beyond f32.
    Limit,
    /// Well formed but inconsistent: a scene the scene builder refuses, a missing section,
    /// sizes or counts that do not match (a solution's header against its lines), a path
    /// that names a folder or no file.
    Invalid,
    /// Any other failure of the operating system (a full disk, a closed pipe).
    Os,
}

impl IoErrorKind {
    /// The kind of an operating-system error.
    #[must_use]
    pub fn of(e: &std::io::Error) -> Self {
        match e.kind() {
            std::io::ErrorKind::NotFound => Self::NotFound,
            std::io::ErrorKind::PermissionDenied => Self::PermissionDenied,
            std::io::ErrorKind::FileTooLarge => Self::Limit,
            std::io::ErrorKind::Unsupported => Self::Unsupported,
            std::io::ErrorKind::InvalidData => Self::Syntax,
            std::io::ErrorKind::InvalidInput | std::io::ErrorKind::IsADirectory => Self::Invalid,
            _ => Self::Os,
        }
    }

    /// A short name (`not found`, `syntax`, ...).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::NotFound => "not found",
            Self::PermissionDenied => "permission denied",
            Self::Syntax => "syntax",
            Self::Unsupported => "unsupported",
            Self::Limit => "limit",
            Self::Invalid => "invalid",
            Self::Os => "os",
        }
    }
}

/// A load or save error: its kind, the file and, where known, the 1-based line.
///
/// ```
/// use raster_io::{IoErrorKind, load_scene};
/// let e = load_scene(std::path::Path::new("no/such/scene.toml")).unwrap_err();
/// assert_eq!(e.kind, IoErrorKind::NotFound);
/// assert_eq!(e.path, std::path::Path::new("no/such/scene.toml"));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IoError {
    /// What kind of failure.
    pub kind: IoErrorKind,
    /// The file at fault.
    pub path: PathBuf,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl IoError {
    /// A syntax error in `path` at `line`.
    pub fn at(path: &Path, line: usize, message: impl Into<String>) -> Self {
        Self {
            kind: IoErrorKind::Syntax,
            path: path.to_path_buf(),
            line: Some(line),
            message: message.into(),
        }
    }
    /// An inconsistency in `path` as a whole ([`IoErrorKind::Invalid`]; see
    /// [`IoError::with_kind`] for others).
    pub fn file(path: &Path, message: impl Into<String>) -> Self {
        Self {
            kind: IoErrorKind::Invalid,
            path: path.to_path_buf(),
            line: None,
            message: message.into(),
        }
    }
    /// An operating-system error on `path` while doing `what` ("cannot read"), its kind
    /// taken from the error ([`IoErrorKind::of`]).
    pub fn os(path: &Path, what: &str, e: &std::io::Error) -> Self {
        Self::file(path, format!("{what}: {e}")).with_kind(IoErrorKind::of(e))
    }
    /// An error of the `image` crate on `path` while doing `what`.
    pub(crate) fn image(path: &Path, what: &str, e: &image::ImageError) -> Self {
        let kind = match e {
            image::ImageError::IoError(io) => IoErrorKind::of(io),
            image::ImageError::Decoding(_) => IoErrorKind::Syntax,
            image::ImageError::Unsupported(_) => IoErrorKind::Unsupported,
            image::ImageError::Limits(_) => IoErrorKind::Limit,
            image::ImageError::Encoding(_) | image::ImageError::Parameter(_) => {
                IoErrorKind::Invalid
            }
        };
        Self::file(path, format!("{what}: {e}")).with_kind(kind)
    }
    /// The same error with another kind.
    #[must_use]
    pub fn with_kind(mut self, kind: IoErrorKind) -> Self {
        self.kind = kind;
        self
    }
}

impl fmt::Display for IoError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}:{}: {}", self.path.display(), l, self.message),
            None => write!(f, "{}: {}", self.path.display(), self.message),
        }
    }
}

impl std::error::Error for IoError {}

/// 1-based line of byte offset `offset` in `text`.
#[must_use]
pub fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}
