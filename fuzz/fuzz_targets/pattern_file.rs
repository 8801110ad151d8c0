//! Fuzz target: arbitrary bytes through the spatial pattern file reader
//! (`SpatialPattern::from_bytes` → pattern or `PatternFileError`). Any panic,
//! abort, hang or out-of-memory is a bug; a pattern that reads back serialises
//! to the same bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sqd_sim::spatial_pattern::SpatialPattern;

fuzz_target!(|data: &[u8]| {
    if let Ok(p) = SpatialPattern::from_bytes(data) {
        assert_eq!(p.to_bytes(), data);
    }
});
