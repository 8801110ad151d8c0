//! [`SimLog`], the handle the simulator writes through: the MCAP writer runs
//! inline or on a background thread that is fed batches of cycles.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::thread::JoinHandle;

use super::error::LogError;
use super::writer::{LogSetup, LogWriter};
use crate::sim::{Sensors, Simulator};

/// Control cycles handed to the background writer at a time (one wake-up of
/// its thread per batch, not per cycle).
pub const LOG_BATCH_CYCLES: usize = 16;

/// Batches that may wait for the background writer; beyond that the
/// simulation loop waits for it. With the batch being filled and the one being
/// written, at most `(LOG_QUEUE_BATCHES + 2) · LOG_BATCH_CYCLES` cycles
/// (64, 0.128 s at T = 2 ms) are not yet in the file: a killed process loses
/// these on top of the open chunk.
pub const LOG_QUEUE_BATCHES: usize = 2;

/// One control cycle for the background writer.
#[derive(Default)]
struct CycleRecord {
    sensors: Sensors,
    targets: Vec<f64>,
    /// `(gait column, value)` set since the previous cycle, in call order.
    gait: Vec<(usize, f64)>,
}

/// Up to [`LOG_BATCH_CYCLES`] cycles; the records come back to be filled again.
#[derive(Default)]
struct Batch {
    cycles: Vec<CycleRecord>,
    len: usize,
}

enum Job {
    Cycles(Box<Batch>),
    Footsteps(Vec<[f64; 3]>),
}

/// The background writer: the thread owns the [`LogWriter`].
struct Worker {
    jobs: SyncSender<Job>,
    recycled: Receiver<Box<Batch>>,
    /// The batch being filled.
    batch: Box<Batch>,
    /// Batches in circulation besides `batch` (at most `LOG_QUEUE_BATCHES + 1`).
    batches: usize,
    thread: JoinHandle<Result<(), LogError>>,
}

enum Sink {
    Inline(Box<LogWriter>),
    Background(Worker),
}

/// An open MCAP log of one simulation. Created with [`SimLog::create`] and handed to
/// [`Simulator::attach_log`]; the simulator writes one sample per control cycle.
pub struct SimLog {
    path: PathBuf,
    gait_fields: Vec<String>,
    /// `(gait column, value)` set since the last cycle.
    gait: Vec<(usize, f64)>,
    sink: Option<Sink>,
}

impl SimLog {
    /// Creates (or overwrites) `path` and writes the header records: schemas,
    /// channels, the metadata (every simulator parameter, the robot, the load
    /// report, and `setup.metadata`), the URDF as an attachment and on
    /// `/robot_description`. With [`LogSetup::background`] the cycles that follow
    /// are written by a thread of their own.
    ///
    /// # Errors
    /// [`LogError::Io`] if the file cannot be created or the writer thread cannot
    /// be started, [`LogError::Mcap`] on a write error,
    /// [`LogError::InvalidSetup`] for a gait field name outside `[A-Za-z0-9_]`,
    /// one the simulator writes itself (or `t`), one given twice, or a
    /// metadata record named [`super::SIM_METADATA`].
    pub fn create(path: &Path, sim: &Simulator, setup: LogSetup) -> Result<Self, LogError> {
        let background = setup.background;
        let writer = LogWriter::create(path, sim, setup)?;
        let gait_fields = writer.gait_fields().to_vec();
        let sink = if background {
            Sink::Background(Worker::start(writer, path)?)
        } else {
            Sink::Inline(Box::new(writer))
        };
        Ok(Self {
            path: path.to_path_buf(),
            gait_fields,
            gait: Vec::new(),
            sink: Some(sink),
        })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Gait field names, in column order.
    pub fn gait_fields(&self) -> &[String] {
        &self.gait_fields
    }

    /// Sets gait field `name` for the following cycles (until set again).
    ///
    /// # Errors
    /// [`LogError::UnknownGaitField`] if the log was not created with that
    /// field, or `name` is one the simulator writes itself every cycle
    /// ([`super::SIM_GAIT_FIELDS`]: the value would be overwritten).
    pub fn set_gait(&mut self, name: &str, value: f64) -> Result<(), LogError> {
        let i = self
            .gait_fields
            .iter()
            .position(|f| f == name)
            .filter(|&i| i >= super::SIM_GAIT_FIELDS.len())
            .ok_or_else(|| LogError::UnknownGaitField(name.to_owned()))?;
        self.gait.push((i, value));
        Ok(())
    }

    /// Sets the footsteps drawn in `/sqd/scene`: (x m, y m, yaw rad) each.
    ///
    /// # Errors
    /// The background writer's error, if it has stopped on one.
    pub fn set_footsteps(&mut self, footsteps: &[[f64; 3]]) -> Result<(), LogError> {
        match self.sink.as_mut() {
            Some(Sink::Inline(w)) => {
                w.set_footsteps(footsteps.to_vec());
                Ok(())
            }
            Some(Sink::Background(worker)) => {
                if worker.send_batch().is_err()
                    || worker
                        .jobs
                        .send(Job::Footsteps(footsteps.to_vec()))
                        .is_err()
                {
                    return Err(self.stopped_writer_error());
                }
                Ok(())
            }
            None => Err(LogError::Finished),
        }
    }

    /// Writes one control cycle (see [`LogWriter::write_cycle`]), inline or by
    /// handing a copy to the background writer.
    pub(crate) fn write_cycle(&mut self, s: &Sensors, targets: &[f64]) -> Result<(), LogError> {
        match self.sink.as_mut() {
            Some(Sink::Inline(w)) => {
                for (i, v) in self.gait.drain(..) {
                    w.set_gait(i, v);
                }
                w.write_cycle(s, targets)
            }
            Some(Sink::Background(worker)) => {
                if worker.push(s, targets, &mut self.gait).is_err() {
                    return Err(self.stopped_writer_error());
                }
                Ok(())
            }
            None => Err(LogError::Finished),
        }
    }

    /// Writes the summary, index and footer, and closes the file (after the
    /// background writer has written every cycle handed to it).
    ///
    /// # Errors
    /// [`LogError::Mcap`] or [`LogError::Io`] on a write error (the first one
    /// the background writer met, if it stopped early).
    pub fn finish(mut self) -> Result<(), LogError> {
        match self.sink.take() {
            Some(Sink::Inline(w)) => w.finish(),
            Some(Sink::Background(worker)) => worker.join(),
            None => Err(LogError::Finished),
        }
    }

    /// The error the background writer stopped on (it is then joined; later
    /// calls report [`LogError::Finished`]).
    fn stopped_writer_error(&mut self) -> LogError {
        match self.sink.take() {
            Some(Sink::Background(worker)) => match worker.join() {
                Err(e) => e,
                Ok(()) => LogError::Finished,
            },
            _ => LogError::Finished,
        }
    }
}

impl Drop for SimLog {
    /// Finishes the file as [`SimLog::finish`] would, ignoring errors.
    fn drop(&mut self) {
        match self.sink.take() {
            Some(Sink::Inline(w)) => {
                let _ = w.finish();
            }
            Some(Sink::Background(worker)) => {
                let _ = worker.join();
            }
            None => {}
        }
    }
}

impl Worker {
    fn start(mut writer: LogWriter, path: &Path) -> Result<Self, LogError> {
        let (jobs, incoming) = mpsc::sync_channel::<Job>(LOG_QUEUE_BATCHES);
        let (give_back, recycled) = mpsc::channel::<Box<Batch>>();
        let thread = std::thread::Builder::new()
            .name("sqd-log".into())
            .spawn(move || {
                for job in incoming {
                    match job {
                        Job::Cycles(batch) => {
                            for rec in &batch.cycles[..batch.len] {
                                for &(i, v) in &rec.gait {
                                    writer.set_gait(i, v);
                                }
                                writer.write_cycle(&rec.sensors, &rec.targets)?;
                            }
                            // The simulation side may be gone already.
                            let _ = give_back.send(batch);
                        }
                        Job::Footsteps(f) => writer.set_footsteps(f),
                    }
                }
                writer.finish()
            })
            .map_err(|source| LogError::Io {
                path: path.to_path_buf(),
                source,
            })?;
        Ok(Self {
            jobs,
            recycled,
            batch: Box::default(),
            batches: 0,
            thread,
        })
    }

    /// Copies one cycle into the batch, and hands the batch over when full.
    /// `Err(())` if the writer has stopped.
    fn push(
        &mut self,
        s: &Sensors,
        targets: &[f64],
        gait: &mut Vec<(usize, f64)>,
    ) -> Result<(), ()> {
        let b = &mut self.batch;
        if b.len == b.cycles.len() {
            b.cycles.push(CycleRecord::default());
        }
        let rec = &mut b.cycles[b.len];
        rec.sensors.clone_from(s);
        rec.targets.clear();
        rec.targets.extend_from_slice(targets);
        rec.gait.clear();
        rec.gait.append(gait);
        b.len += 1;
        if b.len == LOG_BATCH_CYCLES {
            self.send_batch()?;
        }
        Ok(())
    }

    /// Hands the batch being filled (if not empty) to the writer and takes an
    /// empty one: a recycled one, a new one while fewer than
    /// `LOG_QUEUE_BATCHES + 1` circulate, else the next one the writer gives
    /// back (waiting for it). `Err(())` if the writer has stopped.
    fn send_batch(&mut self) -> Result<(), ()> {
        if self.batch.len == 0 {
            return Ok(());
        }
        let next = match self.recycled.try_recv() {
            Ok(b) => b,
            Err(_) if self.batches <= LOG_QUEUE_BATCHES => {
                self.batches += 1;
                Box::default()
            }
            Err(_) => self.recycled.recv().map_err(|_| ())?,
        };
        let full = std::mem::replace(&mut self.batch, next);
        self.batch.len = 0;
        self.jobs.send(Job::Cycles(full)).map_err(|_| ())
    }

    /// Hands over the last batch, closes the queue and waits for the writer to
    /// write everything out and finish the file.
    fn join(mut self) -> Result<(), LogError> {
        let sent = self.send_batch();
        drop(self.jobs);
        let written = self.thread.join().unwrap_or(Err(LogError::WriterPanicked));
        match (written, sent) {
            (Err(e), _) => Err(e),
            (Ok(()), Err(())) => Err(LogError::Finished),
            (Ok(()), Ok(())) => Ok(()),
        }
    }
}
