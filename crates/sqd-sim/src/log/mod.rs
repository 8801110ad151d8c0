//! MCAP logs of simulations that open in Foxglove, and a reader that turns them back into arrays.
//!
//! Topics (see [`topics`]): `/tf` (`foxglove.FrameTransforms`), `/joint_states` and
//! `/sqd/joint_targets` (`foxglove.JointStates`), `/robot_description`
//! (`std_msgs/msg/String`, ros2msg + cdr), `/sqd/scene` (`foxglove.SceneUpdate`),
//! `/sqd/gait` (JSON scalars, extensible by the caller). Every message is stamped
//! (log time, publish time, and its own timestamp) with simulation time. Chunks are
//! closed every `chunk_seconds` of simulation time, so a killed writer loses at most
//! that much (plus, with the default background writer, the at most
//! `(LOG_QUEUE_BATCHES + 2) · LOG_BATCH_CYCLES` cycles it has not written yet);
//! [`read_log`] returns everything before the damage.

mod cdr;
mod error;
mod framing;
mod gait;
mod joint_states;
mod reader;
mod scene;
mod sim_log;
mod staged_file;
mod tf;
mod writer;

pub use cdr::{decode_string, encode_string};
pub use error::LogError;
pub use framing::{MAX_CHUNK_BYTES, MAX_COMPRESSION_RATIO};
pub use gait::{GaitRow, SIM_GAIT_FIELDS};
pub use reader::{read_log, read_log_bytes, LogData};
pub use sim_log::{SimLog, LOG_BATCH_CYCLES, LOG_QUEUE_BATCHES};
pub use tf::{joint_transform, quaternion_mul, rotate, rpy_to_quaternion, RobotFrames};
pub use writer::{topics, LogSetup, SIM_METADATA};
