//! What can go wrong in a command, each error with what to do about it.

use std::io;
use std::path::PathBuf;

use forcectl::ConfigError;
use forcectl_cli::program::RunError;
use forcectl_log::LogError;
use forcectl_log::SeriesError;
use forcectl_model::ModelError;
use forcectl_sim::design::DesignError;
use forcectl_sim::identify::IdentifyError;

/// An error of a `forcectl` command. Its message says what failed and what
/// to do; `main` prints it and exits with status 1.
#[derive(Debug, thiserror::Error)]
pub(crate) enum CliError {
    /// A combination of arguments that clap cannot check on its own.
    #[error("{0}")]
    Usage(String),
    /// A configuration a block refused.
    #[error("configuration refused: {0}")]
    Config(#[from] ConfigError),
    /// A design computation failed.
    #[error("design computation failed: {0}")]
    Design(#[from] DesignError),
    /// A file or folder could not be written.
    #[error("cannot {action} '{}': {source}{}", path.display(), hint(source))]
    Io {
        /// What was being done, e.g. "create the output folder next to".
        action: &'static str,
        /// The path concerned.
        path: PathBuf,
        /// The operating system's error.
        source: io::Error,
    },
    /// The identification refused the data.
    #[error("cannot identify the force loop: {0}")]
    Identify(#[from] IdentifyError),
    /// The log lacks what the identification needs.
    #[error("cannot identify the force loop: {0}")]
    Series(#[from] SeriesError),
    /// The MCAP log could not be read.
    #[error("cannot read the log: {0}")]
    ReadLog(LogError),
    /// The MCAP log could not be written.
    #[error("cannot write the log: {0}")]
    Log(#[from] LogError),
    /// The task program is malformed (the rendered error, with file, line,
    /// column and the source line).
    #[error("{0}")]
    Program(String),
    /// The program failed while running.
    #[error("{0}")]
    Run(RunError),
    /// The robot model could not be loaded.
    #[error("robot model: {0}")]
    Model(#[from] ModelError),
    /// A plot could not be drawn.
    #[error("cannot draw {what}: {message}")]
    Plot {
        /// Which plot.
        what: String,
        /// The plotting library's message.
        message: String,
    },
}

/// The advice for an I/O error.
fn hint(e: &io::Error) -> &'static str {
    match e.kind() {
        io::ErrorKind::PermissionDenied => " (choose a folder you can write to)",
        io::ErrorKind::NotFound => " (create the parent folder first, or choose another path)",
        io::ErrorKind::AlreadyExists => " (remove it, or choose another path)",
        io::ErrorKind::StorageFull => " (free some disk space)",
        _ => "",
    }
}

impl CliError {
    /// An I/O error on `path` while doing `action`.
    pub(crate) fn io(action: &'static str, path: impl Into<PathBuf>) -> impl FnOnce(io::Error) -> CliError {
        let path = path.into();
        move |source| CliError::Io { action, path, source }
    }
}
