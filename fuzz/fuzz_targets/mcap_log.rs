//! Fuzz target: arbitrary bytes through the MCAP log reader
//! (`sqd_sim::log::read_log_bytes` → arrays or `LogError`). Any panic, abort,
//! hang or out-of-memory is a bug; a result's per-cycle series must agree in
//! length.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sqd_sim::log::read_log_bytes;

fuzz_target!(|data: &[u8]| {
    if let Ok(log) = read_log_bytes(data) {
        let (n, nj) = (log.len(), log.joint_names.len());
        assert_eq!(log.q.len(), n * nj);
        assert_eq!(log.base_position.len(), n);
    }
});
