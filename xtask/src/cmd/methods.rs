//! `cargo xtask methods`: the registered hidden-surface methods, one name per line.

use std::process::ExitCode;

use anyhow::Result;

use crate::registry::method::Method;

/// Runs `methods`.
pub fn run() -> Result<ExitCode> {
    for m in Method::ALL {
        out!("{}", m.name());
    }
    Ok(ExitCode::SUCCESS)
}
