//! Reading an sqd simulation log back into arrays, including logs cut short by a crash.
//!
//! Records are read front to back (`framing::for_each_record`, which bounds every
//! length read from the file before the `mcap` parser sees a record), so no summary
//! section is needed. A file whose writer was killed ends inside a chunk (whose
//! length field the writer has not patched yet): everything before that chunk is
//! returned, i.e. the data up to the last complete chunk, and [`LogData::truncated`]
//! says why reading stopped. (A finished file cut short elsewhere may also yield the
//! complete messages of the cut chunk's readable prefix.) The per-cycle series are
//! cut to their common length, so every sample index has all of its series.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use foxglove::schemas::{FrameTransforms, JointStates};
use foxglove::Decode;
use mcap::records::Record;

use super::cdr;
use super::error::LogError;
use super::framing::for_each_record;
use super::writer::topics;

/// The arrays of one simulation log. Per-cycle series share the sample index `i`
/// (`t[i]`); joint arrays are row-major `n_samples × n_joints`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LogData {
    /// Sample times (simulation time), s.
    pub t: Vec<f64>,
    /// Movable joint names: the columns of the joint arrays.
    pub joint_names: Vec<String>,
    /// Joint positions, rad, `n_samples × n_joints`.
    pub q: Vec<f64>,
    /// Joint velocities, rad/s.
    pub qd: Vec<f64>,
    /// Servo torques, N·m.
    pub tau: Vec<f64>,
    /// Joint targets q*, rad.
    pub q_target: Vec<f64>,
    /// Root link position, m.
    pub base_position: Vec<[f64; 3]>,
    /// Root link orientation, quaternion (x, y, z, w).
    pub base_orientation: Vec<[f64; 4]>,
    /// Gait field names in column order.
    pub gait_fields: Vec<String>,
    /// Gait scalars by field name, one per sample (NaN where null).
    pub gait: BTreeMap<String, Vec<f64>>,
    /// Metadata records: name → key → value (`sqd.sim` holds the simulator parameters).
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// The URDF text from `/robot_description`.
    pub robot_description: Option<String>,
    /// `Some(reason)` when the file ended early (e.g. its writer was killed): the data
    /// above is everything up to the last complete chunk.
    pub truncated: Option<String>,
}

impl LogData {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether the log holds no sample.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// Reads the log at `path` (see the module documentation for truncated files).
///
/// # Errors
/// [`LogError::Io`] if the file cannot be read, [`LogError::Decode`] for a message
/// that does not decode, [`LogError::NotASimLog`] if nothing at all could be read
/// as an sqd log (a file that is not MCAP, or has no `/joint_states` message).
pub fn read_log(path: &Path) -> Result<LogData, LogError> {
    let bytes = std::fs::read(path).map_err(|source| LogError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let data = read_log_bytes(&bytes)?;
    if data.joint_names.is_empty() {
        return Err(match data.truncated {
            Some(reason) if data.metadata.is_empty() => {
                LogError::Mcap(format!("{}: {reason}", path.display()))
            }
            _ => LogError::NotASimLog(path.to_path_buf()),
        });
    }
    Ok(data)
}

fn decode_err(topic: &str, reason: impl ToString) -> LogError {
    LogError::Decode {
        topic: topic.to_owned(),
        reason: reason.to_string(),
    }
}

/// Reads a log from memory; see [`read_log`]. An empty result (no joint names) is not an error here.
///
/// # Errors
/// [`LogError::Decode`] for a message that does not decode, [`LogError::Malformed`]
/// for a complete record whose lengths contradict the file (memory stays bounded by
/// a multiple of `bytes.len()`: see [`super::MAX_COMPRESSION_RATIO`]).
pub fn read_log_bytes(bytes: &[u8]) -> Result<LogData, LogError> {
    let mut out = LogData::default();
    let mut topics_by_id: HashMap<u16, String> = HashMap::new();
    let mut tf_t: Vec<f64> = Vec::new();
    let mut gait_rows: Vec<serde_json::Map<String, serde_json::Value>> = Vec::new();
    let mut target_rows = 0usize;
    let mut finished = false;
    let stopped = for_each_record(bytes, |rec| {
        match rec {
            Record::Channel(c) => {
                topics_by_id.insert(c.id, c.topic);
            }
            Record::Metadata(m) => {
                out.metadata.insert(m.name, m.metadata);
            }
            Record::DataEnd(_) | Record::Footer(_) => finished = true,
            Record::Message { header, data } => {
                let Some(topic) = topics_by_id.get(&header.channel_id) else {
                    return Ok(());
                };
                let t = header.log_time as f64 * 1e-9;
                match topic.as_str() {
                    topics::JOINT_STATES => {
                        let js =
                            JointStates::decode(&data[..]).map_err(|e| decode_err(topic, e))?;
                        if out.joint_names.is_empty() {
                            out.joint_names = js.joints.iter().map(|j| j.name.clone()).collect();
                        } else if js.joints.len() != out.joint_names.len() {
                            return Err(decode_err(topic, "joint count changed within the log"));
                        }
                        out.t.push(t);
                        for j in &js.joints {
                            out.q.push(j.position.unwrap_or(f64::NAN));
                            out.qd.push(j.velocity.unwrap_or(f64::NAN));
                            out.tau.push(j.effort.unwrap_or(f64::NAN));
                        }
                    }
                    topics::JOINT_TARGETS => {
                        let js =
                            JointStates::decode(&data[..]).map_err(|e| decode_err(topic, e))?;
                        out.q_target
                            .extend(js.joints.iter().map(|j| j.position.unwrap_or(f64::NAN)));
                        target_rows += 1;
                    }
                    topics::TF => {
                        let tf =
                            FrameTransforms::decode(&data[..]).map_err(|e| decode_err(topic, e))?;
                        let Some(base) =
                            tf.transforms.iter().find(|f| f.parent_frame_id == "world")
                        else {
                            return Err(decode_err(topic, "no world → root transform"));
                        };
                        let p = base.translation.unwrap_or_default();
                        let r = base.rotation.unwrap_or_default();
                        out.base_position.push([p.x, p.y, p.z]);
                        out.base_orientation.push([r.x, r.y, r.z, r.w]);
                        tf_t.push(t);
                    }
                    topics::GAIT => {
                        let row: serde_json::Map<String, serde_json::Value> =
                            serde_json::from_slice(&data).map_err(|e| decode_err(topic, e))?;
                        gait_rows.push(row);
                    }
                    topics::ROBOT_DESCRIPTION => {
                        out.robot_description = Some(
                            cdr::decode_string(&data)
                                .ok_or_else(|| decode_err(topic, "bad CDR string"))?,
                        );
                    }
                    _ => {}
                }
            }
            _ => {}
        }
        Ok(())
    })?;
    out.truncated = stopped;
    if !finished && out.truncated.is_none() {
        out.truncated =
            Some("the file ends without a data-end record (its writer did not finish)".into());
    }
    // Field order from the metadata; else from the first row.
    out.gait_fields = out
        .metadata
        .get(super::writer::SIM_METADATA)
        .and_then(|m| m.get("log.gait_fields"))
        .map(|s| s.split(',').map(str::to_owned).collect())
        .or_else(|| {
            gait_rows
                .first()
                .map(|r| r.keys().filter(|k| *k != "t").cloned().collect())
        })
        .unwrap_or_default();
    // Per-cycle series to their common length.
    let nj = out.joint_names.len();
    let n = [out.t.len(), tf_t.len(), gait_rows.len(), target_rows]
        .into_iter()
        .min()
        .unwrap_or(0);
    out.t.truncate(n);
    out.q.truncate(n * nj);
    out.qd.truncate(n * nj);
    out.tau.truncate(n * nj);
    out.q_target.truncate(n * nj);
    out.base_position.truncate(n);
    out.base_orientation.truncate(n);
    for f in &out.gait_fields {
        let col = gait_rows[..n]
            .iter()
            .map(|r| {
                r.get(f)
                    .and_then(serde_json::Value::as_f64)
                    .unwrap_or(f64::NAN)
            })
            .collect();
        out.gait.insert(f.clone(), col);
    }
    Ok(out)
}
