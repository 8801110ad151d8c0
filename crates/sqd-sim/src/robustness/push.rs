//! The push of a trial: its direction, the gait phase it is applied in and
//! its whole-body velocity change.

/// Horizontal direction of a push (world frame, x forward, y left).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// +x.
    Forward,
    /// −x.
    Backward,
    /// +y.
    Left,
    /// −y.
    Right,
}

impl Direction {
    /// The four directions.
    pub const ALL: [Direction; 4] = [
        Direction::Forward,
        Direction::Backward,
        Direction::Left,
        Direction::Right,
    ];

    /// Unit vector `[x, y]`.
    pub fn unit(self) -> [f64; 2] {
        match self {
            Direction::Forward => [1.0, 0.0],
            Direction::Backward => [-1.0, 0.0],
            Direction::Left => [0.0, 1.0],
            Direction::Right => [0.0, -1.0],
        }
    }

    /// Lower-case name (`"forward"`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Direction::Forward => "forward",
            Direction::Backward => "backward",
            Direction::Left => "left",
            Direction::Right => "right",
        }
    }
}

/// Phase of the gait in which a push is applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// One foot loaded, the other swinging.
    SingleSupport,
    /// Both feet loaded.
    DoubleSupport,
}

impl Phase {
    /// Both phases.
    pub const ALL: [Phase; 2] = [Phase::SingleSupport, Phase::DoubleSupport];

    /// Name (`"single support"`, `"double support"`).
    pub fn name(self) -> &'static str {
        match self {
            Phase::SingleSupport => "single support",
            Phase::DoubleSupport => "double support",
        }
    }
}

/// Largest push `dv` a trial accepts (m/s): ten times what any humanoid
/// survives, and far below where the impulse `M·dv` would vanish in the
/// simulator's f32 (from about 1e30 m/s a push silently did nothing).
pub const MAX_PUSH_DV: f64 = 10.0;

/// An impulse on the root link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Push {
    /// Direction.
    pub direction: Direction,
    /// Phase (the instant is the experiment's [`PushInstant`](super::PushInstant) of this phase).
    pub phase: Phase,
    /// Whole-body velocity change `Δv = J / M` (m/s), in `[0, MAX_PUSH_DV]`.
    pub dv: f64,
}
