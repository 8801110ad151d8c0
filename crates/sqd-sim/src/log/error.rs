//! Errors of MCAP log writing and reading.

use std::path::PathBuf;

/// Why a log could not be written or read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LogError {
    /// A file could not be created, written or read.
    #[error("log file {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The MCAP layer failed (writing, or a corrupt record while reading).
    #[error("MCAP: {0}")]
    Mcap(String),
    /// A message could not be decoded.
    #[error("cannot decode a message on {topic}: {reason}")]
    Decode {
        /// The topic of the message.
        topic: String,
        /// What went wrong.
        reason: String,
    },
    /// The file is not an sqd simulation log (no `/joint_states` channel).
    #[error("{0} is not an sqd simulation log (no /joint_states messages)")]
    NotASimLog(PathBuf),
    /// A [`super::LogSetup`] entry the log cannot carry (`what`: `gait field`
    /// or `metadata record`; `name`: the entry; `reason`: why).
    #[error("log setup: {what} '{name}' {reason}")]
    InvalidSetup {
        /// The kind of entry.
        what: &'static str,
        /// The entry as given.
        name: String,
        /// Why it is refused.
        reason: &'static str,
    },
    /// A gait field was set that the log was not created with.
    #[error("unknown gait field '{0}' (declare it in LogSetup::gait_fields)")]
    UnknownGaitField(String),
    /// A complete record of the file contradicts its own sizes (a length prefix
    /// that overruns the record, a chunk larger than the limits): the file is
    /// corrupt, not merely cut short.
    #[error("corrupt MCAP {record} record at byte {offset}: {reason}")]
    Malformed {
        /// Byte offset of the record (in the file, or in its decompressed chunk).
        offset: u64,
        /// The kind of record (`channel`, `chunk`, ...).
        record: &'static str,
        /// Which length is wrong, and by how much.
        reason: String,
    },
    /// The log was used after [`SimLog::finish`](super::SimLog::finish) or
    /// after its background writer stopped on an error (reported once, by the
    /// call that found it).
    #[error("the log is finished (or its writer stopped on an earlier error)")]
    Finished,
    /// The background writer thread panicked (a bug: please report it).
    #[error("the log's background writer thread panicked")]
    WriterPanicked,
}

impl From<mcap::McapError> for LogError {
    fn from(e: mcap::McapError) -> Self {
        LogError::Mcap(e.to_string())
    }
}
