//! Where scene files come from: the file system, or files embedded in memory.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A place to read files from, by path.
pub trait Source {
    /// The bytes of the file at `path`.
    ///
    /// # Errors
    /// The operating system's error; [`FileSystem`] gives `FileTooLarge` over
    /// [`MAX_INPUT_BYTES`].
    fn read(&self, path: &Path) -> std::io::Result<Vec<u8>>;
}

/// Largest input file accepted (1 GiB): a memory cap, so that a wrong path (a disk image, a
/// device) gives a clear error instead of exhausting memory.
pub const MAX_INPUT_BYTES: u64 = 1 << 30;

/// The file system.
#[derive(Debug, Clone, Copy, Default)]
pub struct FileSystem;

impl Source for FileSystem {
    fn read(&self, path: &Path) -> std::io::Result<Vec<u8>> {
        let len = std::fs::metadata(path)?.len();
        if len > MAX_INPUT_BYTES {
            return Err(std::io::Error::new(
                std::io::ErrorKind::FileTooLarge,
                format!("the file is {len} bytes, over the {MAX_INPUT_BYTES}-byte input cap"),
            ));
        }
        std::fs::read(path)
    }
}

/// Files held in memory (embedded scenes, tests), looked up by exact path.
#[derive(Debug, Clone, Default)]
pub struct Memory {
    files: HashMap<PathBuf, Vec<u8>>,
}

impl Memory {
    /// An empty set of files.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }
    /// Adds a file.
    #[must_use]
    pub fn with(mut self, path: impl Into<PathBuf>, data: impl Into<Vec<u8>>) -> Self {
        self.files.insert(path.into(), data.into());
        self
    }
}

impl Source for Memory {
    fn read(&self, path: &Path) -> std::io::Result<Vec<u8>> {
        self.files
            .get(path)
            .cloned()
            .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"))
    }
}

/// Reads `path` as UTF-8 text, naming the first line that is not.
///
/// # Errors
/// An [`crate::error::IoError`] of the operating system's kind when the file cannot be read (not
/// found, permission, over [`MAX_INPUT_BYTES`]: limit), of kind syntax with the line when
/// it is not UTF-8.
pub fn read_text(source: &dyn Source, path: &Path) -> Result<String, crate::error::IoError> {
    let bytes = source
        .read(path)
        .map_err(|e| crate::error::IoError::os(path, "cannot read", &e))?;
    String::from_utf8(bytes).map_err(|e| {
        let line = crate::error::line_of(
            &String::from_utf8_lossy(&e.as_bytes()[..e.utf8_error().valid_up_to()]),
            usize::MAX,
        );
        crate::error::IoError::at(path, line, "not UTF-8 text")
    })
}
