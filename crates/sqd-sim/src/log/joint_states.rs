//! The `/joint_states` (measured q, q̇, τ) and `/sqd/joint_targets` (q*) messages,
//! kept from cycle to cycle: the joint names are set once, each cycle only
//! overwrites the numbers, so writing a cycle allocates nothing.

use foxglove::schemas::{JointState, JointStates, Timestamp};

/// A `foxglove.JointStates` message with one entry per joint, named and empty.
pub fn named_joint_states(names: &[String]) -> JointStates {
    JointStates {
        timestamp: None,
        joints: names
            .iter()
            .map(|n| JointState {
                name: n.clone(),
                ..JointState::default()
            })
            .collect(),
    }
}

/// Sets the numbers of `msg` (built by [`named_joint_states`]): joint k gets
/// position `q[k]` (rad or m), velocity `qd[k]` (rad/s or m/s), effort `tau[k]`
/// (N·m or N); a value missing from a shorter slice is left out of the message
/// (the targets message passes only positions: `qd = tau = &[]`).
pub fn set_joint_states(
    msg: &mut JointStates,
    stamp: Timestamp,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) {
    msg.timestamp = Some(stamp);
    for (k, j) in msg.joints.iter_mut().enumerate() {
        j.position = q.get(k).copied();
        j.velocity = qd.get(k).copied();
        j.effort = tau.get(k).copied();
    }
}
