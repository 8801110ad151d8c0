//! The paper's Fig. 4 problem, shared by the sagittal benches: the default
//! step plan's commands on its 1501-node grid and the model at com_height 0.8 m.

use sqd::core::commands::StepPlan;
use sqd::core::sqd::Sqd;

/// `(model, p_cmd, v_cmd)` of Fig. 4, each command of length N + 1 = 1501.
pub fn fig4_commands() -> (Sqd, Vec<f64>, Vec<f64>) {
    let plan = StepPlan::default();
    let len = plan.node_len().expect("Fig. 4 plan");
    let (mut x, mut p_cmd, mut v_cmd) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
    plan.commands(&mut x, &mut p_cmd, &mut v_cmd)
        .expect("commands");
    let sqd = Sqd::new(plan.dx, 0.8, 1.0, plan.eps, 9.81).expect("model");
    (sqd, p_cmd, v_cmd)
}
