//! The MCAP log reader's memory is bounded by its input: every length read
//! from a file is checked against the file before anything is allocated for it
//! (`sqd_sim::log`, framing of the records). Regression test of the fuzz finding
//! `tests/data/malformed/log/oversized_string_length.mcap` (655 bytes that made
//! `read_log_bytes` allocate 4 GiB), plus hand-built files with each kind of
//! oversized length.
//!
//! A counting global allocator records the peak of live heap bytes during each
//! read; reads run one at a time (a mutex) so the peak is the read's own.

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use sqd_sim::log::{read_log_bytes, LogData, LogError, MAX_COMPRESSION_RATIO};

struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(live, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// Reads `bytes` and returns the result with the peak of heap bytes allocated
/// during the read (above what was live before it).
fn measured_read(bytes: &[u8]) -> (Result<LogData, LogError>, usize) {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let result = read_log_bytes(bytes);
    let peak = PEAK.load(Ordering::Relaxed).saturating_sub(before);
    (result, peak)
}

/// The memory a read of `len` bytes may take: a decompressed chunk is at most
/// `MAX_COMPRESSION_RATIO` times the file, the parsed arrays and the record
/// copies a small multiple of it, plus a fixed 1 MiB for the decoder's state
/// (a zstd decompression context is ~160 KiB).
fn budget(len: usize) -> usize {
    (1 << 20) + 4 * MAX_COMPRESSION_RATIO as usize * len
}

const MAGIC: &[u8] = b"\x89MCAP0\r\n";

fn record(opcode: u8, body: &[u8]) -> Vec<u8> {
    let mut r = vec![opcode];
    r.extend_from_slice(&(body.len() as u64).to_le_bytes());
    r.extend_from_slice(body);
    r
}

fn string(s: &str) -> Vec<u8> {
    let mut b = (s.len() as u32).to_le_bytes().to_vec();
    b.extend_from_slice(s.as_bytes());
    b
}

/// An MCAP file: magic, a header record, then `records`.
fn file(records: &[Vec<u8>]) -> Vec<u8> {
    let mut f = MAGIC.to_vec();
    f.extend(record(0x01, &[string(""), string("test")].concat()));
    for r in records {
        f.extend_from_slice(r);
    }
    f
}

fn assert_malformed(bytes: &[u8], record: &str, what: &str) {
    let (result, peak) = measured_read(bytes);
    match result {
        Err(e @ LogError::Malformed { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains(record), "{what}: {msg}");
        }
        other => panic!("{what}: expected LogError::Malformed, got {other:?}"),
    }
    assert!(
        peak <= budget(bytes.len()),
        "{what}: {peak} bytes allocated for a {}-byte file",
        bytes.len()
    );
}

#[test]
fn the_fuzz_finding_is_a_typed_error_in_bounded_memory() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/malformed/log/oversized_string_length.mcap");
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    assert_eq!(bytes.len(), 655, "the stored fuzz finding");
    assert_malformed(&bytes, "channel", "fuzz finding");
}

#[test]
fn every_oversized_length_is_a_typed_error_in_bounded_memory() {
    // A channel whose topic claims u32::MAX bytes.
    let mut channel = vec![1, 0, 0, 0];
    channel.extend_from_slice(&u32::MAX.to_le_bytes());
    channel.extend_from_slice(b"/chatter");
    assert_malformed(&file(&[record(0x04, &channel)]), "channel", "topic length");

    // Metadata whose map holds a key claiming 1 GiB.
    let mut metadata = string("m");
    let mut map = (1u32 << 30).to_le_bytes().to_vec();
    map.extend_from_slice(b"key");
    metadata.extend_from_slice(&(map.len() as u32).to_le_bytes());
    metadata.extend(map);
    assert_malformed(&file(&[record(0x0C, &metadata)]), "metadata", "map key");

    // An attachment whose data claims u64::MAX bytes.
    let mut attachment = vec![0u8; 16];
    attachment.extend(string("a"));
    attachment.extend(string("b"));
    attachment.extend_from_slice(&u64::MAX.to_le_bytes());
    attachment.extend_from_slice(&[0; 4]);
    assert_malformed(
        &file(&[record(0x09, &attachment)]),
        "attachment",
        "attachment data length",
    );

    // A zstd chunk of 13 bytes claiming to decompress to 1 TiB.
    let mut chunk = vec![0u8; 16];
    chunk.extend_from_slice(&(1u64 << 40).to_le_bytes());
    chunk.extend_from_slice(&[0; 4]);
    chunk.extend(string("zstd"));
    let data = [0x28, 0xb5, 0x2f, 0xfd, 0, 0, 0, 0, 0, 0, 0, 0, 0];
    chunk.extend_from_slice(&(data.len() as u64).to_le_bytes());
    chunk.extend_from_slice(&data);
    assert_malformed(&file(&[record(0x06, &chunk)]), "chunk", "uncompressed size");

    // A chunk whose records claim u64::MAX bytes.
    let mut chunk = vec![0u8; 16];
    chunk.extend_from_slice(&0u64.to_le_bytes());
    chunk.extend_from_slice(&[0; 4]);
    chunk.extend(string(""));
    chunk.extend_from_slice(&u64::MAX.to_le_bytes());
    assert_malformed(&file(&[record(0x06, &chunk)]), "chunk", "chunk data length");
}

#[test]
fn a_record_longer_than_the_file_is_a_truncation_in_bounded_memory() {
    // What a killed writer leaves: a chunk whose length is still the
    // placeholder u64::MAX. The records before it are kept.
    let mut bytes = file(&[]);
    bytes.push(0x06);
    bytes.extend_from_slice(&u64::MAX.to_le_bytes());
    bytes.extend_from_slice(&[0; 100]);
    let (result, peak) = measured_read(&bytes);
    let data = result.expect("a truncated file is not an error");
    let reason = data.truncated.expect("reported as truncated");
    assert!(reason.contains("claims"), "{reason}");
    assert!(peak <= budget(bytes.len()), "{peak} bytes");
}
