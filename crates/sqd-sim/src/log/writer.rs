//! Writing a simulation to MCAP: robot, joints, scene and gait scalars, stamped with sim time.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use foxglove::schemas::{FrameTransforms, JointStates, SceneUpdate, Timestamp};
use foxglove::Encode;
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, WriteOptions, Writer};
use rapier3d_urdf::urdf_rs;

use super::cdr;
use super::error::LogError;
use super::gait::{GaitRow, GAIT_SCHEMA_NAME};
use super::joint_states::{named_joint_states, set_joint_states};
use super::scene::scene;
use super::staged_file::StagedFile;
use super::tf::RobotFrames;
use crate::sim::{Sensors, Simulator};

/// Topic names of an sqd simulation log.
pub mod topics {
    /// `foxglove.FrameTransforms`: world → root link, parent → child for every URDF joint.
    pub const TF: &str = "/tf";
    /// `foxglove.JointStates`: measured q, q̇, τ of the movable joints.
    pub const JOINT_STATES: &str = "/joint_states";
    /// `foxglove.JointStates`: the joint targets q* (position only).
    pub const JOINT_TARGETS: &str = "/sqd/joint_targets";
    /// `std_msgs/msg/String` (ros2msg + cdr): the URDF text, once at t = 0.
    pub const ROBOT_DESCRIPTION: &str = "/robot_description";
    /// `foxglove.SceneUpdate`: footsteps, ZMP, CoM, support polygon.
    pub const SCENE: &str = "/sqd/scene";
    /// `sqd.Gait` (JSON): named scalars per cycle.
    pub const GAIT: &str = "/sqd/gait";
}

/// Name of the MCAP metadata record holding the simulator parameters.
pub const SIM_METADATA: &str = "sqd.sim";

/// How a log is written.
#[derive(Clone, Debug, PartialEq)]
pub struct LogSetup {
    /// Gait fields beyond the simulator's own (names of `[A-Za-z0-9_]`), set with
    /// [`SimLog::set_gait`](super::SimLog::set_gait) before each cycle.
    pub gait_fields: Vec<String>,
    /// Extra metadata records (record name → key → value), e.g. the walk's parameters.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// A chunk is closed (written whole) after this much simulation time, s (default 1.0):
    /// a killed writer loses at most this much of the log (and the background
    /// writer's queue, see `background`).
    pub chunk_seconds: f64,
    /// `/sqd/scene` is written every this many cycles (default 10: 50 Hz at T = 2 ms).
    pub scene_every: u32,
    /// Compress chunks with zstd (default true).
    pub compress: bool,
    /// Encode, compress and write on a background thread (default true), so the
    /// simulation loop only copies each cycle's sensors into a recycled buffer
    /// and hands them over in batches of [`super::LOG_BATCH_CYCLES`]; the file
    /// is identical either way. At most [`super::LOG_QUEUE_BATCHES`] batches
    /// wait (the loop waits when the writer falls that far behind).
    pub background: bool,
}

impl Default for LogSetup {
    fn default() -> Self {
        Self {
            gait_fields: Vec::new(),
            metadata: BTreeMap::new(),
            chunk_seconds: 1.0,
            scene_every: 10,
            compress: true,
            background: true,
        }
    }
}

struct Channels {
    tf: u16,
    joints: u16,
    targets: u16,
    scene: u16,
    gait: u16,
}

/// The MCAP writer of one simulation log: it encodes and writes each cycle on
/// the thread that calls it ([`super::SimLog`] runs it inline or on its own
/// thread).
pub(super) struct LogWriter {
    writer: Writer<StagedFile>,
    path: PathBuf,
    ch: Channels,
    seq: u32,
    cycles: u64,
    frames: RobotFrames,
    joint_states: JointStates,
    joint_targets: JointStates,
    gait: GaitRow,
    footsteps: Vec<[f64; 3]>,
    foot_size: [f64; 2],
    setup: LogSetup,
    last_flush_t: f64,
    buf: Vec<u8>,
}

fn ns(t: f64) -> u64 {
    (t * 1e9).round().max(0.0) as u64
}

fn stamp(t: f64) -> Timestamp {
    let n = ns(t);
    Timestamp::new((n / 1_000_000_000) as u32, (n % 1_000_000_000) as u32)
}

impl LogWriter {
    /// Creates (or overwrites) `path` and writes the header records (see
    /// [`super::SimLog::create`]).
    pub(super) fn create(path: &Path, sim: &Simulator, setup: LogSetup) -> Result<Self, LogError> {
        let refuse = |what, name: &String, reason| LogError::InvalidSetup {
            what,
            name: name.clone(),
            reason,
        };
        for (i, f) in setup.gait_fields.iter().enumerate() {
            if f.is_empty() || !f.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(refuse("gait field", f, "is not a name of [A-Za-z0-9_]"));
            }
            if f == "t" || super::gait::SIM_GAIT_FIELDS.contains(&f.as_str()) {
                return Err(refuse(
                    "gait field",
                    f,
                    "is written by the simulator itself: choose another name",
                ));
            }
            if setup.gait_fields[..i].contains(f) {
                return Err(refuse("gait field", f, "is given twice"));
            }
        }
        if let Some(name) = setup.metadata.keys().find(|n| *n == SIM_METADATA) {
            return Err(refuse(
                "metadata record",
                name,
                "is the simulator's own record of its parameters",
            ));
        }
        let io = |source| LogError::Io {
            path: path.to_path_buf(),
            source,
        };
        let file = File::create(path).map_err(io)?;
        let options = WriteOptions::new()
            .compression(setup.compress.then_some(mcap::Compression::Zstd))
            .profile("")
            .library(concat!("sqd-sim ", env!("CARGO_PKG_VERSION")))
            // Chunks are closed by time (`chunk_seconds`); this is only a size cap.
            .chunk_size(Some(64 * 1024 * 1024))
            // Single-threaded zstd (the crate's default is one worker thread per
            // physical core): chunks of `chunk_seconds` are far too small for
            // worker threads to pay off, and the compression stays on this thread.
            .compression_threads(0)
            // zstd level 1 instead of the default 3: on the walk's log it is
            // both faster (the walk with logging went from 11.5x to 13x real
            // time) and 1.5 % smaller (4.79 vs 4.86 MB).
            .compression_level(1);
        let mut writer = options.create(StagedFile::new(file))?;
        let no_meta = BTreeMap::new();
        let proto = |w: &mut Writer<_>,
                     s: Option<foxglove::Schema>,
                     topic: &str|
         -> Result<u16, LogError> {
            let s = s.ok_or_else(|| LogError::Mcap(format!("no schema for {topic}")))?;
            let id = w.add_schema(&s.name, &s.encoding, &s.data)?;
            Ok(w.add_channel(id, topic, "protobuf", &no_meta)?)
        };
        let tf = proto(&mut writer, FrameTransforms::get_schema(), topics::TF)?;
        let joints = proto(&mut writer, JointStates::get_schema(), topics::JOINT_STATES)?;
        let targets = proto(
            &mut writer,
            JointStates::get_schema(),
            topics::JOINT_TARGETS,
        )?;
        let scene_ch = proto(&mut writer, SceneUpdate::get_schema(), topics::SCENE)?;
        let gait = GaitRow::new(&setup.gait_fields);
        let gait_schema = writer.add_schema(
            GAIT_SCHEMA_NAME,
            "jsonschema",
            gait.json_schema().as_bytes(),
        )?;
        let gait_ch = writer.add_channel(gait_schema, topics::GAIT, "json", &no_meta)?;
        let desc_schema = writer.add_schema(
            cdr::STRING_SCHEMA_NAME,
            cdr::STRING_SCHEMA_ENCODING,
            cdr::STRING_SCHEMA.as_bytes(),
        )?;
        let desc_ch =
            writer.add_channel(desc_schema, topics::ROBOT_DESCRIPTION, "cdr", &no_meta)?;

        let desc = sim.description();
        let mut meta = sim.config().to_metadata();
        meta.insert("robot.name".into(), desc.urdf.name.clone());
        meta.insert("robot.mass".into(), sim.mass().to_string());
        meta.insert("robot.joint_names".into(), sim.joint_names().join(","));
        meta.insert("robot.foot_links".into(), sim.foot_links().join(","));
        meta.insert(
            "robot.kp".into(),
            sim.kp()
                .iter()
                .map(f64::to_string)
                .collect::<Vec<_>>()
                .join(","),
        );
        meta.insert(
            "robot.kd".into(),
            sim.kd()
                .iter()
                .map(f64::to_string)
                .collect::<Vec<_>>()
                .join(","),
        );
        for (i, note) in sim.load_report().notes.iter().enumerate() {
            meta.insert(format!("load_report.{i}"), note.clone());
        }
        meta.insert("log.chunk_seconds".into(), setup.chunk_seconds.to_string());
        meta.insert("log.scene_every".into(), setup.scene_every.to_string());
        meta.insert("log.gait_fields".into(), gait.names().join(","));
        writer.write_metadata(&Metadata {
            name: SIM_METADATA.into(),
            metadata: meta,
        })?;
        for (name, m) in &setup.metadata {
            writer.write_metadata(&Metadata {
                name: name.clone(),
                metadata: m.clone(),
            })?;
        }
        writer.attach(&Attachment {
            log_time: 0,
            create_time: 0,
            name: "robot.urdf".into(),
            media_type: "application/xml".into(),
            data: desc.urdf_text.as_bytes().into(),
        })?;
        writer.write_to_known_channel(
            &MessageHeader {
                channel_id: desc_ch,
                sequence: 0,
                log_time: 0,
                publish_time: 0,
            },
            &cdr::encode_string(&desc.urdf_text),
        )?;

        let children: Vec<&str> = desc
            .urdf
            .joints
            .iter()
            .map(|j| j.child.link.as_str())
            .collect();
        let root_link = desc
            .urdf
            .links
            .iter()
            .find(|l| !children.contains(&l.name.as_str()))
            .map(|l| l.name.clone())
            .unwrap_or_default();
        let foot_size = foot_size(&desc.urdf, sim.foot_links()[0]);
        Ok(Self {
            writer,
            path: path.to_path_buf(),
            ch: Channels {
                tf,
                joints,
                targets,
                scene: scene_ch,
                gait: gait_ch,
            },
            seq: 1,
            cycles: 0,
            frames: RobotFrames::new(&desc.urdf, &root_link),
            joint_states: named_joint_states(sim.joint_names()),
            joint_targets: named_joint_states(sim.joint_names()),
            gait,
            footsteps: Vec::new(),
            foot_size,
            setup,
            last_flush_t: 0.0,
            buf: Vec::with_capacity(4096),
        })
    }

    /// Gait field names, in column order.
    pub(super) fn gait_fields(&self) -> &[String] {
        self.gait.names()
    }

    /// Sets gait column `i` (an index into [`Self::gait_fields`]) for the
    /// following cycles (until set again).
    pub(super) fn set_gait(&mut self, i: usize, value: f64) {
        self.gait.set(i, value);
    }

    /// Sets the footsteps drawn in `/sqd/scene`: (x m, y m, yaw rad) each.
    pub(super) fn set_footsteps(&mut self, footsteps: Vec<[f64; 3]>) {
        self.footsteps = footsteps;
    }

    fn put(&mut self, channel_id: u16, t: f64) -> Result<(), LogError> {
        let n = ns(t);
        self.writer.write_to_known_channel(
            &MessageHeader {
                channel_id,
                sequence: self.seq,
                log_time: n,
                publish_time: n,
            },
            &self.buf,
        )?;
        self.seq = self.seq.wrapping_add(1);
        Ok(())
    }

    /// Writes one control cycle: `/tf`, `/joint_states`, `/sqd/joint_targets`,
    /// `/sqd/gait` always, `/sqd/scene` every `scene_every` cycles. Closes the chunk
    /// once `chunk_seconds` of simulation time have accumulated in it.
    pub(super) fn write_cycle(&mut self, s: &Sensors, targets: &[f64]) -> Result<(), LogError> {
        let t = s.t;
        let st = stamp(t);
        let frames = self
            .frames
            .update(&s.q, (s.base_position, s.base_orientation), st);
        encode_into(frames, &mut self.buf)?;
        self.put(self.ch.tf, t)?;
        set_joint_states(&mut self.joint_states, st, &s.q, &s.qd, &s.tau);
        encode_into(&self.joint_states, &mut self.buf)?;
        self.put(self.ch.joints, t)?;
        set_joint_states(&mut self.joint_targets, st, targets, &[], &[]);
        encode_into(&self.joint_targets, &mut self.buf)?;
        self.put(self.ch.targets, t)?;
        let f = &s.feet;
        let sim_values = [
            s.zmp[0],
            s.zmp[1],
            s.com[0],
            s.com[1],
            s.com[2],
            s.com_velocity[0],
            s.com_velocity[1],
            s.com_velocity[2],
            f[0].wrench[2],
            f[1].wrench[2],
            f[0].cop[0],
            f[0].cop[1],
            f[1].cop[0],
            f[1].cop[1],
            f64::from(u8::from(s.foot_contact[0])),
            f64::from(u8::from(s.foot_contact[1])),
            s.saturated.iter().filter(|x| **x).count() as f64,
        ];
        for (i, v) in sim_values.into_iter().enumerate() {
            self.gait.set(i, v);
        }
        self.buf.clear();
        self.gait.write_json(t, &mut self.buf);
        self.put(self.ch.gait, t)?;
        if self.cycles % u64::from(self.setup.scene_every.max(1)) == 0 {
            let sc = scene(s, &self.footsteps, self.foot_size, st);
            encode_into(&sc, &mut self.buf)?;
            self.put(self.ch.scene, t)?;
        }
        self.cycles += 1;
        if t - self.last_flush_t >= self.setup.chunk_seconds - 1e-9 {
            self.writer.flush()?;
            self.last_flush_t = t;
        }
        Ok(())
    }

    /// Writes the summary, index and footer, and closes the file.
    pub(super) fn finish(mut self) -> Result<(), LogError> {
        self.writer.finish()?;
        let path = self.path.clone();
        self.writer
            .into_inner()
            .flush()
            .map_err(|source| LogError::Io { path, source })
    }
}

/// Encodes `msg` into `buf`, replacing what it held.
fn encode_into(msg: &impl Encode, buf: &mut Vec<u8>) -> Result<(), LogError> {
    buf.clear();
    msg.encode(buf)
        .map_err(|e| LogError::Mcap(format!("encoding: {e}")))
}

/// Length × width (m) of the first box collision of the foot link (0.2 × 0.1 otherwise),
/// for drawing footsteps.
fn foot_size(robot: &urdf_rs::Robot, foot: &str) -> [f64; 2] {
    robot
        .links
        .iter()
        .find(|l| l.name == foot)
        .and_then(|l| {
            l.collision.iter().find_map(|c| match c.geometry {
                urdf_rs::Geometry::Box { size } => Some([size.0[0], size.0[1]]),
                _ => None,
            })
        })
        .unwrap_or([0.2, 0.1])
}
