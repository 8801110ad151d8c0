//! The closed-loop runner: joint targets in every control cycle, sensors out.

use std::collections::VecDeque;

use rapier3d::prelude::*;

use super::config::{Disturbance, SimConfig};
use super::contact::{add_foot_contacts, convex_hull, zmp, ContactSums};
use super::description::RobotDescription;
use super::error::SimError;
use super::joint_limits::arm_violated_limits;
use super::loader::{build_world, LoadReport, LoadedWorld};
use super::lumping::Frame;
use super::noise::Gaussian;
use super::sensors::Sensors;

/// A rapier multibody humanoid on flat ground with stiff PD joint servos.
///
/// Every control cycle of `dt` (default 2 ms) runs `dt / physics_dt` physics steps
/// (default 1 ms) with the joint targets held. Each actuated DoF is a PD servo
///
/// `τ = kp (q* − q) + kd (q̇* − q̇)`,
///
/// realised as the implicit spring-damper of the multibody dynamics (spring `kp` with
/// rest `q* + (kd/kp) q̇*`, damping `kd`), so it is stable at stiff gains
/// (notes/rapier.md). The target velocity q̇* is the backward difference of the
/// targets over one cycle, `(q*_n − q*_{n−1}) / dt`, unless given with
/// [`Self::set_targets_with_velocity`]. τ is reported and compared with the URDF
/// effort limit (saturation is flagged, not enforced). Time is `cycle * dt`.
/// Runs are deterministic: the same description, configuration, initial pose and
/// targets give bit-identical sensors (and logs).
///
/// ```no_run
/// use sqd_sim::sim::{RobotDescription, SimConfig, Simulator};
/// let robot = RobotDescription::from_urdf_file("robot.urdf".as_ref(), &[]).unwrap();
/// let mut sim = Simulator::new(robot, SimConfig::default()).unwrap();
/// let q0 = vec![0.0; sim.joint_names().len()];
/// sim.reset(&q0).unwrap();
/// for _ in 0..500 {
///     sim.set_targets(&q0).unwrap();
///     let s = sim.step().unwrap();
///     let _ = s.zmp;
/// }
/// ```
pub struct Simulator {
    desc: RobotDescription,
    cfg: SimConfig,
    steps_per_cycle: usize,
    lw: LoadedWorld,
    joint_names: Vec<String>,
    kp: Vec<f64>,
    kd: Vec<f64>,
    targets: Vec<f64>,
    target_velocity: Vec<f64>,
    previous_targets: Vec<f64>,
    cycle: u64,
    physics_steps: u64,
    saturation_count: Vec<u64>,
    truth: Sensors,
    out: Sensors,
    delayed: VecDeque<Sensors>,
    rng: Gaussian,
    contact_sums: ContactSums,
    log: Option<crate::log::SimLog>,
    /// Keep rapier's limit row on every limited joint instead of arming only the
    /// violated ones (`joint_limits`); the same steps, for the test that says so.
    pub(super) every_limit_row: bool,
}

impl Simulator {
    /// Loads the robot and places it standing at q = 0 on the ground.
    ///
    /// # Errors
    /// [`SimError::Load`] for any loading problem, [`SimError::InvalidInput`] for a bad
    /// configuration (see [`SimConfig::steps_per_cycle`]) or a gain override naming an
    /// unknown joint.
    pub fn new(robot: RobotDescription, cfg: SimConfig) -> Result<Self, SimError> {
        let steps_per_cycle = cfg.steps_per_cycle()?;
        let lw = build_world(&robot, &cfg)?;
        let joint_names: Vec<String> = lw.joints.iter().map(|j| j.name.clone()).collect();
        for name in cfg.joint_gains.keys() {
            if !joint_names.contains(name) {
                return Err(SimError::InvalidInput {
                    name: "joint_gains",
                    reason: format!("unknown joint '{name}'"),
                });
            }
        }
        let (kp, kd): (Vec<f64>, Vec<f64>) = joint_names
            .iter()
            .map(|n| cfg.joint_gains.get(n).copied().unwrap_or((cfg.kp, cfg.kd)))
            .unzip();
        let n = joint_names.len();
        let mut sim = Self {
            rng: Gaussian::new(cfg.seed),
            desc: robot,
            cfg,
            steps_per_cycle,
            lw,
            joint_names,
            kp,
            kd,
            targets: vec![0.0; n],
            target_velocity: vec![0.0; n],
            previous_targets: vec![0.0; n],
            cycle: 0,
            physics_steps: 0,
            saturation_count: vec![0; n],
            truth: Sensors::default(),
            out: Sensors::default(),
            delayed: VecDeque::new(),
            contact_sums: ContactSums::default(),
            log: None,
            every_limit_row: false,
        };
        sim.reset(&vec![0.0; n])?;
        Ok(sim)
    }

    /// Rebuilds the world with joints at `q0` (rad, length `n_joints`), the root
    /// upright at x = y = 0, lowered so the lowest collision point touches z = 0,
    /// all velocities zero, targets `q0`, time 0. Mimic joints take their coupled
    /// value whatever `q0` says.
    ///
    /// # Errors
    /// [`SimError::LengthMismatch`] / [`SimError::InvalidInput`] for a bad `q0`.
    pub fn reset(&mut self, q0: &[f64]) -> Result<&Sensors, SimError> {
        self.reset_with_base(q0, None, [0.0, 0.0, 0.0, 1.0])
    }

    /// Like [`Self::reset`] with the root link pose given: `base_position` (m; `None`:
    /// x = y = 0 and lowered onto the ground) and `base_orientation` (unit quaternion x, y, z, w).
    ///
    /// # Errors
    /// [`SimError::LengthMismatch`] / [`SimError::InvalidInput`] for bad
    /// arguments, and [`SimError::InvalidInput`] (`reset`) while a log is
    /// attached: the reset sets time back to 0, and the log's time would run
    /// backwards. Finish the log first ([`Self::finish_log`]).
    pub fn reset_with_base(
        &mut self,
        q0: &[f64],
        base_position: Option<[f64; 3]>,
        base_orientation: [f64; 4],
    ) -> Result<&Sensors, SimError> {
        if self.log.is_some() {
            return Err(SimError::InvalidInput {
                name: "reset",
                reason: "a log is attached, and a reset would set its time back to 0: \
                         finish the log first (finish_log, or close_log in Python)"
                    .into(),
            });
        }
        self.check_joint_vector("q0", q0)?;
        let norm = base_orientation.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !norm.is_finite() || (norm - 1.0).abs() > 1e-6 {
            return Err(SimError::InvalidInput {
                name: "base_orientation",
                reason: "must be a unit quaternion (x, y, z, w)".into(),
            });
        }
        if base_position.is_some_and(|p| p.iter().any(|v| !v.is_finite())) {
            return Err(SimError::InvalidInput {
                name: "base_position",
                reason: "must be finite".into(),
            });
        }
        self.lw = build_world(&self.desc, &self.cfg)?;
        let mut q = q0.to_vec();
        for (k, j) in self.lw.joints.iter().enumerate() {
            if let Some((leader, a, b)) = j.mimic {
                q[k] = a * q0[leader] + b;
            }
        }
        let rot = Rotation::from_xyzw(
            base_orientation[0] as Real,
            base_orientation[1] as Real,
            base_orientation[2] as Real,
            base_orientation[3] as Real,
        );
        let p = base_position.unwrap_or([0.0; 3]);
        let pose = Pose::from_parts(Vector::new(p[0] as Real, p[1] as Real, p[2] as Real), rot);
        self.pose_robot(&q, pose);
        if base_position.is_none() {
            let lowest = self.lowest_point();
            let lowered = Pose::from_parts(pose.translation - Vector::new(0.0, 0.0, lowest), rot);
            self.pose_robot(&q, lowered);
        }
        self.targets.copy_from_slice(&q);
        self.previous_targets.copy_from_slice(&q);
        self.target_velocity.iter_mut().for_each(|v| *v = 0.0);
        self.cycle = 0;
        self.physics_steps = 0;
        self.saturation_count.iter_mut().for_each(|c| *c = 0);
        self.rng = Gaussian::new(self.cfg.seed);
        self.delayed.clear();
        self.apply_gains();
        self.apply_targets();
        self.contact_sums.clear(&mut self.truth.feet);
        self.contact_sums.finish(&mut self.truth.feet);
        self.sense(&vec![false; q.len()]);
        self.publish();
        Ok(&self.out)
    }

    /// Sets the joint targets q* (rad, length `n_joints`) held during the next cycles.
    /// Entries of mimic joints are ignored (their DoF follows the leader).
    ///
    /// # Errors
    /// [`SimError::LengthMismatch`] or [`SimError::InvalidInput`] (non-finite entry).
    pub fn set_targets(&mut self, q_target: &[f64]) -> Result<(), SimError> {
        self.check_joint_vector("q_target", q_target)?;
        self.targets.copy_from_slice(q_target);
        let dt = self.cfg.dt;
        for ((v, q), p) in self
            .target_velocity
            .iter_mut()
            .zip(q_target)
            .zip(&self.previous_targets)
        {
            *v = (q - p) / dt;
        }
        self.apply_targets();
        Ok(())
    }

    /// Sets the joint targets q* (rad) and target velocities q̇* (rad/s), both length `n_joints`.
    ///
    /// # Errors
    /// [`SimError::LengthMismatch`] or [`SimError::InvalidInput`] (non-finite entry).
    pub fn set_targets_with_velocity(
        &mut self,
        q_target: &[f64],
        qd_target: &[f64],
    ) -> Result<(), SimError> {
        self.check_joint_vector("q_target", q_target)?;
        self.check_joint_vector("qd_target", qd_target)?;
        self.targets.copy_from_slice(q_target);
        self.target_velocity.copy_from_slice(qd_target);
        self.apply_targets();
        Ok(())
    }

    /// Sets the servo gains of joint `index`: `kp` (N·m/rad) and `kd` (N·m·s/rad).
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] for an index out of range or a negative / non-finite gain.
    pub fn set_gains(&mut self, index: usize, kp: f64, kd: f64) -> Result<(), SimError> {
        if index >= self.kp.len() || !(kp.is_finite() && kp >= 0.0 && kd.is_finite() && kd >= 0.0) {
            return Err(SimError::InvalidInput {
                name: "gains",
                reason: format!("joint index {index} out of range or gain negative / non-finite"),
            });
        }
        self.kp[index] = kp;
        self.kd[index] = kd;
        self.apply_gains();
        self.apply_targets();
        Ok(())
    }

    /// One control cycle with the current targets: `dt / physics_dt` physics steps,
    /// then the sensors. Returns what the controller sees (noise and delay applied).
    ///
    /// # Errors
    /// [`SimError::Diverged`] if the state became non-finite; [`SimError::Log`] if a
    /// log is attached and writing failed.
    pub fn step(&mut self) -> Result<&Sensors, SimError> {
        let n = self.joint_names.len();
        let mut saturated = vec![false; n];
        let pdt = self.cfg.physics_dt;
        self.contact_sums.clear(&mut self.truth.feet);
        let weight = 1.0 / self.steps_per_cycle as f64;
        for _ in 0..self.steps_per_cycle {
            let t0 = self.physics_steps as f64 * pdt;
            let force = self.disturbance_force(t0, pdt);
            if let Some(rb) = self.lw.world.bodies.get_mut(self.lw.root) {
                rb.reset_forces(false);
                if force != [0.0; 3] {
                    rb.add_force(
                        Vector::new(force[0] as Real, force[1] as Real, force[2] as Real),
                        true,
                    );
                }
            }
            // Exact with one substep only (joint_limits.rs).
            if !self.every_limit_row && self.cfg.substeps == 1 {
                if let Some(mb) = self
                    .lw
                    .world
                    .multibody_joints
                    .get_multibody_mut(self.lw.multibody)
                {
                    arm_violated_limits(mb, &self.lw.joints);
                }
            }
            self.lw.world.step();
            self.physics_steps += 1;
            let origins = self.lw.foot_links.map(|i| self.link_pose_index(i).0);
            add_foot_contacts(
                &self.lw.world,
                self.lw.ground,
                &self.lw.feet,
                origins,
                pdt,
                weight,
                &mut self.contact_sums,
                &mut self.truth.feet,
            );
            let (q, qd) = self.joint_state();
            for (k, j) in self.lw.joints.iter().enumerate() {
                if j.mimic.is_none() {
                    let tau = self.servo_torque(k, q[k], qd[k]);
                    saturated[k] |= tau.abs() > j.effort;
                }
            }
        }
        self.cycle += 1;
        self.previous_targets.copy_from_slice(&self.targets);
        for (c, s) in self.saturation_count.iter_mut().zip(&saturated) {
            *c += u64::from(*s);
        }
        self.contact_sums.finish(&mut self.truth.feet);
        self.sense(&saturated);
        let t = self.truth.t;
        if !(self
            .truth
            .base_position
            .iter()
            .chain(&self.truth.com)
            .all(|v| v.is_finite()))
        {
            return Err(SimError::Diverged { t });
        }
        self.publish();
        if let Some(log) = self.log.as_mut() {
            log.write_cycle(&self.truth, &self.targets)?;
        }
        Ok(&self.out)
    }

    /// [`Self::set_targets`] then [`Self::step`].
    ///
    /// # Errors
    /// As [`Self::set_targets`] and [`Self::step`].
    pub fn step_with(&mut self, q_target: &[f64]) -> Result<&Sensors, SimError> {
        self.set_targets(q_target)?;
        self.step()
    }

    /// The sensors of the last cycle as the controller sees them (noise, delay).
    pub fn sensors(&self) -> &Sensors {
        &self.out
    }

    /// The noise-free, undelayed state of the last cycle (what the log records).
    pub fn true_sensors(&self) -> &Sensors {
        &self.truth
    }

    /// Movable URDF joints in URDF order: the layout of every joint array.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Index of the leader joint for each mimic joint (`None` for servoed joints).
    pub fn mimic_leaders(&self) -> Vec<Option<usize>> {
        self.lw
            .joints
            .iter()
            .map(|j| j.mimic.map(|m| m.0))
            .collect()
    }

    /// URDF effort limits, N·m (`f64::INFINITY` where the URDF gives none).
    pub fn effort_limits(&self) -> Vec<f64> {
        self.lw.joints.iter().map(|j| j.effort).collect()
    }

    /// Servo stiffness per joint, N·m/rad.
    pub fn kp(&self) -> &[f64] {
        &self.kp
    }

    /// Servo damping per joint, N·m·s/rad (the URDF `<dynamics damping>` acts in addition).
    pub fn kd(&self) -> &[f64] {
        &self.kd
    }

    /// Current joint targets, rad.
    pub fn targets(&self) -> &[f64] {
        &self.targets
    }

    /// Number of cycles each joint spent saturated since the last reset.
    pub fn saturation_count(&self) -> &[u64] {
        &self.saturation_count
    }

    /// Total mass of the simulated robot (rapier's, after recomputation), kg.
    pub fn mass(&self) -> f64 {
        self.lw.mass
    }

    /// Names of the (left, right) foot links.
    pub fn foot_links(&self) -> [&str; 2] {
        let n = |i: usize| self.desc.urdf.links[self.lw.foot_links[i]].name.as_str();
        [n(0), n(1)]
    }

    /// World pose of URDF link `name` as simulated: position (m) and quaternion (x, y, z, w);
    /// `None` for an unknown link.
    pub fn link_pose(&self, name: &str) -> Option<([f64; 3], [f64; 4])> {
        let i = self.desc.urdf.links.iter().position(|l| l.name == name)?;
        Some(self.link_pose_index(i))
    }

    fn link_pose_index(&self, i: usize) -> ([f64; 3], [f64; 4]) {
        let (b, f) = self.lw.link_frames[i];
        let Some(rb) = self.lw.world.bodies.get(self.lw.bodies[b]) else {
            return ([f64::NAN; 3], [f64::NAN; 4]);
        };
        let p = rb.position();
        let r = p.rotation;
        let body = Frame {
            t: [p.translation.x, p.translation.y, p.translation.z].map(f64::from),
            r: super::lumping::quaternion_matrix([r.x, r.y, r.z, r.w].map(f64::from)),
        };
        let w = body.compose(&f);
        (w.t, w.quaternion())
    }

    /// Substitutions and fallbacks made while loading.
    pub fn load_report(&self) -> &LoadReport {
        &self.lw.report
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.cfg
    }

    /// The robot description.
    pub fn description(&self) -> &RobotDescription {
        &self.desc
    }

    /// Simulation time, s (`cycles * dt`).
    pub fn time(&self) -> f64 {
        self.cycle as f64 * self.cfg.dt
    }

    /// Control cycles since the last reset.
    pub fn cycle(&self) -> u64 {
        self.cycle
    }

    /// Attaches an MCAP log: every following cycle is written to it. The current
    /// state is written immediately as the first sample.
    ///
    /// # Errors
    /// [`SimError::Log`] if writing the first sample fails;
    /// [`SimError::InvalidInput`] (`log`) if a log is attached already (finish
    /// it first: replacing it would leave it unfinished).
    pub fn attach_log(&mut self, mut log: crate::log::SimLog) -> Result<(), SimError> {
        if self.log.is_some() {
            return Err(SimError::InvalidInput {
                name: "log",
                reason: "a log is attached already: finish it first (finish_log)".into(),
            });
        }
        log.write_cycle(&self.truth, &self.targets)?;
        self.log = Some(log);
        Ok(())
    }

    /// The attached log (to set gait fields and footsteps before a cycle).
    pub fn log_mut(&mut self) -> Option<&mut crate::log::SimLog> {
        self.log.as_mut()
    }

    /// Detaches the log and finishes the file (summary, index, footer).
    ///
    /// # Errors
    /// [`SimError::Log`] if finishing fails.
    pub fn finish_log(&mut self) -> Result<(), SimError> {
        if let Some(log) = self.log.take() {
            log.finish()?;
        }
        Ok(())
    }

    fn check_joint_vector(&self, name: &'static str, v: &[f64]) -> Result<(), SimError> {
        if v.len() != self.joint_names.len() {
            return Err(SimError::LengthMismatch {
                name,
                expected: self.joint_names.len(),
                got: v.len(),
            });
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(SimError::InvalidInput {
                name,
                reason: "entries must be finite".into(),
            });
        }
        Ok(())
    }

    fn disturbance_force(&self, t0: f64, pdt: f64) -> [f64; 3] {
        let mut f = [0.0; 3];
        // A physics step [t0, t0 + pdt) receives a push starting inside it (half-step
        // tolerance makes the step at exactly `time` the one that gets it).
        let eps = 0.5 * pdt;
        for d in &self.cfg.disturbances {
            let add = match *d {
                Disturbance::Impulse { time, impulse } => {
                    (time >= t0 - eps && time < t0 + pdt - eps).then(|| impulse.map(|j| j / pdt))
                }
                Disturbance::Force {
                    start,
                    duration,
                    force,
                } => (t0 + eps >= start && t0 + eps < start + duration).then_some(force),
            };
            if let Some(a) = add {
                f.iter_mut().zip(a).for_each(|(x, y)| *x += y);
            }
        }
        f
    }

    fn multibody(&self) -> &Multibody {
        self.lw
            .world
            .multibody_joints
            .get_multibody(self.lw.multibody)
            .unwrap_or_else(|| {
                unreachable!("the robot's multibody exists for the world's lifetime")
            })
    }

    fn multibody_mut(&mut self) -> &mut Multibody {
        self.lw
            .world
            .multibody_joints
            .get_multibody_mut(self.lw.multibody)
            .unwrap_or_else(|| {
                unreachable!("the robot's multibody exists for the world's lifetime")
            })
    }

    fn joint_state(&self) -> (Vec<f64>, Vec<f64>) {
        let mb = self.multibody();
        let vel = mb.generalized_velocity();
        self.lw
            .joints
            .iter()
            .map(|j| {
                let q = mb
                    .link(j.link_id)
                    .map_or(f64::NAN, |l| f64::from(l.joint().coords()[j.axis]));
                (q, f64::from(vel[j.dof]))
            })
            .unzip()
    }

    /// Puts joints at `q` and the root at `pose`, velocities zero.
    fn pose_robot(&mut self, q: &[f64], pose: Pose) {
        let root = self.lw.root;
        if let Some(rb) = self.lw.world.bodies.get_mut(root) {
            rb.set_position(pose, true);
        }
        let joints = self.lw.joints.clone();
        let (q_now, _) = self.joint_state();
        let mbi = self.lw.multibody;
        let world = &mut self.lw.world;
        let Some(mb) = world.multibody_joints.get_multibody_mut(mbi) else {
            return;
        };
        let mut disp: Vec<Real> = vec![0.0; mb.ndofs()];
        for (k, j) in joints.iter().enumerate() {
            disp[j.dof] = (q[k] - q_now[k]) as Real;
        }
        mb.apply_displacements(&disp);
        mb.generalized_velocity_mut().fill(0.0);
        mb.forward_kinematics(&world.bodies, true);
        mb.update_rigid_bodies(&mut world.bodies, true);
        for &h in &self.lw.bodies {
            if let Some(rb) = world.bodies.get_mut(h) {
                rb.set_linvel(Vector::ZERO, true);
                rb.set_angvel(AngVector::ZERO, true);
            }
        }
    }

    /// Lowest z of any robot collider at the current pose, m.
    fn lowest_point(&self) -> Real {
        let w = &self.lw.world;
        self.lw
            .bodies
            .iter()
            .filter_map(|&h| w.bodies.get(h))
            .flat_map(|rb| {
                rb.colliders().iter().filter_map(move |&c| {
                    let col = w.colliders.get(c)?;
                    let pos = rb.position()
                        * col.position_wrt_parent().copied().unwrap_or(Pose::IDENTITY);
                    Some(col.shape().compute_aabb(&pos).mins.z)
                })
            })
            .fold(Real::INFINITY, Real::min)
    }

    fn apply_gains(&mut self) {
        let joints = self.lw.joints.clone();
        let kd = self.kd.clone();
        let mb = self.multibody_mut();
        let damping = mb.damping_mut();
        // Floating base: no damping at all (the multibody default puts 0.1 on its rotation).
        for d in 0..6 {
            damping[d] = 0.0;
        }
        for (k, j) in joints.iter().enumerate() {
            let servo = if j.mimic.is_some() { 0.0 } else { kd[k] };
            damping[j.dof] = (j.damping + servo) as Real;
        }
    }

    /// `τ = kp (q* − q) + kd (q̇* − q̇)` of joint `k`, N·m.
    fn servo_torque(&self, k: usize, q: f64, qd: f64) -> f64 {
        self.kp[k] * (self.targets[k] - q) + self.kd[k] * (self.target_velocity[k] - qd)
    }

    fn apply_targets(&mut self) {
        let Some(mb) = self
            .lw
            .world
            .multibody_joints
            .get_multibody_mut(self.lw.multibody)
        else {
            unreachable!("the robot's multibody exists for the world's lifetime")
        };
        for (k, j) in self.lw.joints.iter().enumerate() {
            if j.mimic.is_some() {
                continue;
            }
            // Spring rest q* + (kd/kp) q̇*: with damping kd this is kp(q* − q) + kd(q̇* − q̇).
            let lead = if self.kp[k] > 0.0 {
                self.kd[k] / self.kp[k]
            } else {
                0.0
            };
            let rest = self.targets[k] + lead * self.target_velocity[k];
            if let Some(link) = mb.link_mut(j.link_id) {
                link.joint
                    .set_spring(j.axis, self.kp[k] as Real, rest as Real);
            }
        }
    }

    /// Reads the true state into `self.truth` (the feet were summed during the cycle).
    fn sense(&mut self, saturated: &[bool]) {
        let (q, qd) = self.joint_state();
        let tau: Vec<f64> = self
            .lw
            .joints
            .iter()
            .enumerate()
            .map(|(k, j)| {
                if j.mimic.is_some() {
                    0.0
                } else {
                    self.servo_torque(k, q[k], qd[k])
                }
            })
            .collect();
        let w = &self.lw.world;
        let v3 = |v: Vector| [f64::from(v.x), f64::from(v.y), f64::from(v.z)];
        // Link velocities from the multibody's generalized velocities and body Jacobians
        // (rows 0..3: CoM linear velocity, 3..6: angular velocity): the rigid bodies'
        // own velocity fields are only refreshed at the start of the next step.
        let mb = self.multibody();
        let gv = mb.generalized_velocity();
        let link_vel = |link: &MultibodyLink| {
            let j = mb.body_jacobian(link.link_id());
            let mut out = [0.0f64; 6];
            for (r, o) in out.iter_mut().enumerate() {
                *o = (0..gv.len())
                    .map(|k| f64::from(j[(r, k)]) * f64::from(gv[k]))
                    .sum();
            }
            out
        };
        let (mut m, mut c, mut v, mut l) = (0.0f64, [0.0f64; 3], [0.0f64; 3], [0.0f64; 3]);
        let mut root_vel = [0.0f64; 6];
        for link in mb.links() {
            let Some(rb) = w.bodies.get(link.rigid_body_handle()) else {
                continue;
            };
            let mi = f64::from(rb.mass());
            let ci = v3(rb.center_of_mass());
            let vi = link_vel(link);
            if link.rigid_body_handle() == self.lw.root {
                root_vel = vi;
            }
            // Angular momentum about the world origin: c_i × m_i v_i + R I_i Rᵀ ω_i.
            let rot = rb.position().rotation;
            let w_local = rot.inverse() * Vector::new(vi[3] as Real, vi[4] as Real, vi[5] as Real);
            let spin = v3(rot
                * (rb
                    .mass_properties()
                    .local_mprops
                    .reconstruct_inertia_matrix()
                    * w_local));
            l[0] += mi * (ci[1] * vi[2] - ci[2] * vi[1]) + spin[0];
            l[1] += mi * (ci[2] * vi[0] - ci[0] * vi[2]) + spin[1];
            l[2] += mi * (ci[0] * vi[1] - ci[1] * vi[0]) + spin[2];
            m += mi;
            for a in 0..3 {
                c[a] += mi * ci[a];
                v[a] += mi * vi[a];
            }
        }
        let s = &mut self.truth;
        s.t = self.cycle as f64 * self.cfg.dt;
        s.com = c.map(|x| x / m);
        s.com_velocity = v.map(|x| x / m);
        // About the CoM: L_G = L_O − c × (m v_G).
        let (cg, p) = (s.com, v);
        s.angular_momentum = [
            l[0] - (cg[1] * p[2] - cg[2] * p[1]),
            l[1] - (cg[2] * p[0] - cg[0] * p[2]),
            l[2] - (cg[0] * p[1] - cg[1] * p[0]),
        ];
        if let Some(root) = w.bodies.get(self.lw.root) {
            let p = root.position();
            s.base_position = v3(p.translation);
            let r = p.rotation;
            s.base_orientation = [r.x, r.y, r.z, r.w].map(f64::from);
            s.base_linear_velocity = [root_vel[0], root_vel[1], root_vel[2]];
            s.base_angular_velocity = [root_vel[3], root_vel[4], root_vel[5]];
        }
        s.zmp = zmp(&s.feet);
        s.foot_contact = [0, 1].map(|i| s.feet[i].wrench[2] > self.cfg.contact_threshold);
        let loaded: Vec<[f64; 2]> = (0..2)
            .filter(|&i| s.foot_contact[i])
            .flat_map(|i| s.feet[i].points.iter().copied())
            .collect();
        s.support_polygon = convex_hull(&loaded);
        s.q = q;
        s.qd = qd;
        s.tau = tau;
        s.saturated = saturated.to_vec();
    }

    /// Applies noise and delay to the true state: `self.out`.
    fn publish(&mut self) {
        let noise = &self.cfg.noise;
        let mut s = self.truth.clone();
        for x in &mut s.q {
            *x += self.rng.sample(noise.q_std);
        }
        for x in &mut s.qd {
            *x += self.rng.sample(noise.qd_std);
        }
        for x in &mut s.base_angular_velocity {
            *x += self.rng.sample(noise.gyro_std);
        }
        if noise.force_std > 0.0 {
            for f in &mut s.feet {
                for x in &mut f.wrench[..3] {
                    *x += self.rng.sample(noise.force_std);
                }
            }
        }
        self.delayed.push_back(s);
        while self.delayed.len() > noise.delay_cycles + 1 {
            self.delayed.pop_front();
        }
        if let Some(front) = self.delayed.front() {
            self.out = front.clone();
        }
    }
}
