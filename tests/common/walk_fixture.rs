//! The paper's walk on the built-in robot as a ready `GaitController`, and a
//! counting global allocator, shared by `tests/control_cycle.rs` and
//! `benches/control_cycle.rs`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

use sqd::core::controller::{
    GaitController, GaitInput, GaitOutput, GaitPattern, GaitRobot, GaitSettings, GaitWorkspace,
    WorkspaceSizes,
};
use sqd::core::walking_pattern::PatternNode;
use sqd::sim::robot_model::RobotModel;
use sqd::sim::spatial_pattern::{plan_walk, SpatialPattern, WalkOptions};
use sqd::sim::walk::{pattern_nodes, WalkSettings};

/// Counts the allocations (alloc, alloc_zeroed, realloc) of threads that
/// enabled counting with [`count_allocations`].
pub struct CountingAllocator;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn note() {
    if COUNTING.with(|c| c.get()) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

// SAFETY: forwards every call unchanged to the system allocator.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Runs `f` with this thread's allocations counted; returns its result and
/// the number of allocations it made.
pub fn count_allocations<T>(f: impl FnOnce() -> T) -> (T, u64) {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    COUNTING.with(|c| c.set(true));
    let out = f();
    COUNTING.with(|c| c.set(false));
    (out, ALLOCATIONS.load(Ordering::Relaxed) - before)
}

/// Everything a controller borrows, owned.
pub struct Fixture {
    pub pattern: SpatialPattern,
    pub nodes: Vec<PatternNode>,
    pub robot: GaitRobot,
    pub settings: GaitSettings,
    pub gp: Vec<f64>,
    pub window: Vec<f64>,
    pub py: Vec<f64>,
}

impl Fixture {
    /// The paper's walk (three 0.5 m steps) planned on the built-in robot,
    /// with the paper's gains and the terminal ramp of `sqd walk`.
    pub fn paper_walk() -> Self {
        let model = RobotModel::builtin().expect("built-in robot");
        let pattern = plan_walk(&model, &WalkOptions::default()).expect("plan");
        let nodes = pattern_nodes(&model, &pattern).expect("nodes");
        let robot = GaitRobot {
            legs: *model.legs(),
            leg_joints: *model.leg_joint_indices(),
            n_joints: model.joint_names().len(),
            sole: model.sole().expect("sole"),
        };
        let mut settings = GaitSettings::new(pattern.com_height);
        // The terminal speed ramp of `sqd walk`, so its passes are covered too.
        settings.tracker.terminal_ramp_nodes = WalkSettings::default().terminal_ramp_nodes;
        let sizes = WorkspaceSizes::new(nodes.len(), 0.002, settings.preview_horizon).unwrap();
        Self {
            pattern,
            nodes,
            robot,
            settings,
            gp: vec![0.0; sizes.preview_gains],
            window: vec![0.0; sizes.previewed_zmp],
            py: vec![0.0; sizes.py_star],
        }
    }

    /// The controller over this fixture.
    pub fn controller(&mut self) -> GaitController<'_> {
        GaitController::new(
            self.settings,
            self.robot,
            GaitPattern {
                v_star: &self.pattern.v,
                px_star: &self.pattern.px,
                nodes: &self.nodes,
            },
            GaitWorkspace {
                preview_gains: &mut self.gp,
                previewed_zmp: &mut self.window,
                py_star: &mut self.py,
            },
        )
        .expect("controller")
    }
}

/// Sensors of a stiff position-controlled robot that tracks the commands:
/// the CoM where the reference (plus the stabilizer's offset) puts it, the
/// speed of the SQD node, the ZMP lagging the desired one by 10 ms.
pub fn ideal_sensors(out: &GaitOutput<'_>, input: &mut GaitInput) {
    let d = out.stabilizer.com_offset;
    input.com = [out.com_ref[0] + d[0], out.com_ref[1] + d[1], out.com_ref[2]];
    let st = &out.tracker;
    let v = (1.0 - st.h) * st.speed + st.h * st.next_speed;
    input.com_velocity = [v, out.lateral_com[1], 0.0];
    let a = 0.002 / 0.01;
    for (z, r) in input.zmp.iter_mut().zip(out.stabilizer.zmp_desired) {
        *z += a * (r - *z);
    }
    input.foot_force = [300.0, 300.0];
    // A trunk leaning 0.3° forward, as the built-in robot's does in single
    // support (used with GaitSettings::swing_pitch_gain > 0), and rolled
    // 0.3° (used with GaitSettings::swing_roll_gain > 0, the default).
    input.base_pitch = Some(0.005);
    input.base_roll = Some(0.005);
}
