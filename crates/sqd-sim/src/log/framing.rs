//! The record framing of an MCAP file, checked against the file's own sizes
//! before any record is parsed.
//!
//! The `mcap` crate's record parser trusts the length prefixes inside a record
//! (a string of a channel record claiming 4 GiB is allocated whole before it is
//! read), so a tiny corrupt file could exhaust memory. Here every length read
//! from the file is bounded first: a record's length by the bytes left in the
//! file, every length-prefixed field (string, byte array, map) by the bytes left
//! in its record, and a chunk's uncompressed size by [`MAX_CHUNK_BYTES`] and by
//! [`MAX_COMPRESSION_RATIO`] times its compressed size. Only then does
//! [`mcap::read::parse_record`] see the record; chunks are decompressed here
//! (into a buffer of exactly the checked size) and their records checked the
//! same way. Memory is thus bounded by a multiple of the file size.
//!
//! Layouts: <https://mcap.dev/spec> (record opcodes 0x01–0x0F).

use mcap::records::Record;

use super::error::LogError;

/// Largest uncompressed chunk accepted, bytes (256 MiB): the writer closes a
/// chunk at 64 MiB ([`super::SimLog`]), so 4× its cap.
pub const MAX_CHUNK_BYTES: u64 = 256 << 20;

/// Largest ratio of a chunk's uncompressed to compressed size accepted. The
/// most repetitive sqd log (a robot standing still) compresses 4× with zstd
/// (measured on the `tests/log_crash.rs` child log); 256 leaves a wide margin
/// and still bounds a chunk's memory by 256 × its size in the file.
pub const MAX_COMPRESSION_RATIO: u64 = 256;

const MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// One field of a record layout.
#[derive(Clone, Copy)]
enum Field {
    /// Fixed-size integer of this many bytes.
    Fixed(usize),
    /// `u32` length, then that many bytes (string, byte array, or a map/array of
    /// fixed-size entries).
    Prefixed32,
    /// `u32` byte length, then `string → string` entries.
    StringMap,
    /// `u64` length, then that many bytes.
    Prefixed64,
}

use Field::{Fixed, Prefixed32, Prefixed64, StringMap};

/// The record name and field layout of `opcode` (chunks are handled apart);
/// `None` for opcodes the spec does not define (skipped unparsed by `mcap`).
fn layout(opcode: u8) -> Option<(&'static str, &'static [Field])> {
    Some(match opcode {
        0x01 => ("header", &[Prefixed32, Prefixed32]),
        0x02 => ("footer", &[Fixed(8), Fixed(8), Fixed(4)]),
        0x03 => ("schema", &[Fixed(2), Prefixed32, Prefixed32, Prefixed32]),
        0x04 => (
            "channel",
            &[Fixed(2), Fixed(2), Prefixed32, Prefixed32, StringMap],
        ),
        0x05 => ("message", &[Fixed(2), Fixed(4), Fixed(8), Fixed(8)]),
        0x07 => ("message index", &[Fixed(2), Prefixed32]),
        0x08 => (
            "chunk index",
            &[
                Fixed(8),
                Fixed(8),
                Fixed(8),
                Fixed(8),
                Prefixed32,
                Fixed(8),
                Prefixed32,
                Fixed(8),
                Fixed(8),
            ],
        ),
        0x09 => (
            "attachment",
            &[
                Fixed(8),
                Fixed(8),
                Prefixed32,
                Prefixed32,
                Prefixed64,
                Fixed(4),
            ],
        ),
        0x0A => (
            "attachment index",
            &[
                Fixed(8),
                Fixed(8),
                Fixed(8),
                Fixed(8),
                Fixed(8),
                Prefixed32,
                Prefixed32,
            ],
        ),
        0x0B => (
            "statistics",
            &[
                Fixed(8),
                Fixed(2),
                Fixed(4),
                Fixed(4),
                Fixed(4),
                Fixed(4),
                Fixed(8),
                Fixed(8),
                Prefixed32,
            ],
        ),
        0x0C => ("metadata", &[Prefixed32, StringMap]),
        0x0D => ("metadata index", &[Fixed(8), Fixed(8), Prefixed32]),
        0x0E => ("summary offset", &[Fixed(1), Fixed(8), Fixed(8)]),
        0x0F => ("data end", &[Fixed(4)]),
        _ => return None,
    })
}

/// A cursor over one record body; every read is bounded by the body.
struct Body<'a> {
    bytes: &'a [u8],
    pos: usize,
    /// Offset of the record in the file (or in its chunk), for messages.
    offset: u64,
    record: &'static str,
}

impl<'a> Body<'a> {
    fn malformed(&self, reason: String) -> LogError {
        LogError::Malformed {
            offset: self.offset,
            record: self.record,
            reason,
        }
    }

    fn take(&mut self, n: u64, what: &str) -> Result<&'a [u8], LogError> {
        let left = self.bytes.len() - self.pos;
        match usize::try_from(n) {
            Ok(n) if n <= left => {
                let out = &self.bytes[self.pos..self.pos + n];
                self.pos += n;
                Ok(out)
            }
            _ => Err(self.malformed(format!(
                "{what} needs {n} bytes, {left} remain in the record"
            ))),
        }
    }

    fn uint(&mut self, size: usize, what: &str) -> Result<u64, LogError> {
        let b = self.take(size as u64, what)?;
        let mut le = [0u8; 8];
        le[..b.len()].copy_from_slice(b);
        Ok(u64::from_le_bytes(le))
    }

    fn prefixed(&mut self, len_size: usize, what: &str) -> Result<&'a [u8], LogError> {
        let n = self.uint(len_size, what)?;
        self.take(n, what)
    }

    /// Checks the fields of `layout`; trailing bytes are allowed (the spec lets
    /// records grow fields).
    fn check(&mut self, layout: &[Field]) -> Result<(), LogError> {
        for (i, field) in layout.iter().enumerate() {
            let what = format!("field {i}");
            match *field {
                Fixed(n) => {
                    self.take(n as u64, &what)?;
                }
                Prefixed32 => {
                    self.prefixed(4, &what)?;
                }
                Prefixed64 => {
                    self.prefixed(8, &what)?;
                }
                StringMap => {
                    let map = self.prefixed(4, &what)?;
                    let mut entries = Body {
                        bytes: map,
                        pos: 0,
                        offset: self.offset,
                        record: self.record,
                    };
                    while entries.pos < map.len() {
                        entries.prefixed(4, &format!("a key of the map (field {i})"))?;
                        entries.prefixed(4, &format!("a value of the map (field {i})"))?;
                    }
                }
            }
        }
        Ok(())
    }
}

/// How a walk over the records ended.
enum End {
    /// At the footer or the end of the bytes.
    Done,
    /// At a record cut short by the end of the file (a killed writer's last
    /// chunk), or a record `mcap` could not parse: the reason.
    Stopped(String),
}

/// Walks the records of `bytes` (after the magic, for a file; a chunk's
/// decompressed records otherwise), checking each one, then hands it parsed to
/// `visit`.
fn walk(
    bytes: &[u8],
    start: usize,
    in_chunk: bool,
    visit: &mut dyn FnMut(Record<'_>) -> Result<(), LogError>,
) -> Result<End, LogError> {
    let mut pos = start;
    while pos < bytes.len() {
        let offset = pos as u64;
        let left = bytes.len() - pos;
        let cut = |what: String| -> Result<End, LogError> {
            if in_chunk {
                Err(LogError::Malformed {
                    offset,
                    record: "chunk",
                    reason: what,
                })
            } else {
                Ok(End::Stopped(what))
            }
        };
        if left < 9 {
            return cut(format!(
                "the file ends {left} bytes into the record header at byte {offset}"
            ));
        }
        let opcode = bytes[pos];
        let mut len = [0u8; 8];
        len.copy_from_slice(&bytes[pos + 1..pos + 9]);
        let len = u64::from_le_bytes(len);
        let body_start = pos + 9;
        let body_end = match usize::try_from(len) {
            Ok(l) if l <= left - 9 => body_start + l,
            _ => {
                return cut(format!(
                    "the record at byte {offset} (opcode {opcode:#04x}) claims {len} bytes, \
                     the file has {} left (its writer did not finish it)",
                    left - 9
                ))
            }
        };
        let body = &bytes[body_start..body_end];
        pos = body_end;
        if opcode == 0x06 {
            if in_chunk {
                return Err(LogError::Malformed {
                    offset,
                    record: "chunk",
                    reason: "a chunk inside a chunk".into(),
                });
            }
            if let End::Stopped(reason) = chunk(body, offset, visit)? {
                return Ok(End::Stopped(reason));
            }
            continue;
        }
        if let Some((record, fields)) = layout(opcode) {
            Body {
                bytes: body,
                pos: 0,
                offset,
                record,
            }
            .check(fields)?;
        }
        match mcap::read::parse_record(opcode, body) {
            Ok(rec) => visit(rec)?,
            Err(e) => return Ok(End::Stopped(format!("record at byte {offset}: {e}"))),
        }
        if opcode == 0x02 {
            return Ok(End::Done);
        }
    }
    Ok(End::Done)
}

/// Checks and decompresses one chunk record, then walks its records.
fn chunk(
    body: &[u8],
    offset: u64,
    visit: &mut dyn FnMut(Record<'_>) -> Result<(), LogError>,
) -> Result<End, LogError> {
    let mut b = Body {
        bytes: body,
        pos: 0,
        offset,
        record: "chunk",
    };
    b.take(16, "the message times")?;
    let uncompressed_size = b.uint(8, "uncompressed_size")?;
    b.take(4, "uncompressed_crc")?;
    let compression = b.prefixed(4, "compression")?;
    let data = b.prefixed(8, "records")?;
    let compressed = data.len() as u64;
    let limit = MAX_CHUNK_BYTES.min(compressed.max(1).saturating_mul(MAX_COMPRESSION_RATIO));
    if uncompressed_size > limit {
        return Err(b.malformed(format!(
            "uncompressed_size {uncompressed_size} exceeds the limit {limit} \
             (min of {MAX_CHUNK_BYTES} and {MAX_COMPRESSION_RATIO} × {compressed} compressed bytes)"
        )));
    }
    let records = match compression {
        b"" => {
            if uncompressed_size != compressed {
                return Err(b.malformed(format!(
                    "uncompressed chunk of {compressed} bytes claims uncompressed_size {uncompressed_size}"
                )));
            }
            std::borrow::Cow::Borrowed(data)
        }
        b"zstd" => {
            // `uncompressed_size` is bounded above, so is this buffer.
            let out = zstd::bulk::decompress(data, uncompressed_size as usize)
                .map_err(|e| b.malformed(format!("zstd: {e}")))?;
            if out.len() as u64 != uncompressed_size {
                return Err(b.malformed(format!(
                    "decompresses to {} bytes, uncompressed_size says {uncompressed_size}",
                    out.len()
                )));
            }
            std::borrow::Cow::Owned(out)
        }
        other => {
            return Err(b.malformed(format!(
                "unsupported compression {:?}",
                String::from_utf8_lossy(other)
            )))
        }
    };
    walk(&records, 0, true, visit)
}

/// Visits every record of the MCAP file `bytes` in file order, the records of
/// each chunk in place of the chunk, after checking its framing (module
/// documentation). Stops at the footer.
///
/// Returns `None` when the walk reached the footer or the end of the bytes
/// cleanly, or `Some(reason)` when it stopped early: no magic, a record cut
/// short by the end of the file (what a killed writer leaves), or a record the
/// `mcap` parser rejects. Everything before that point has been visited.
///
/// # Errors
/// [`LogError::Malformed`] for a complete record whose own lengths overrun it
/// (or a chunk whose sizes are impossible or beyond the limits); whatever
/// `visit` returns.
pub fn for_each_record(
    bytes: &[u8],
    mut visit: impl FnMut(Record<'_>) -> Result<(), LogError>,
) -> Result<Option<String>, LogError> {
    if !bytes.starts_with(MAGIC) {
        return Ok(Some(format!(
            "not an MCAP file: {} bytes without the MCAP magic",
            bytes.len()
        )));
    }
    Ok(match walk(bytes, MAGIC.len(), false, &mut visit)? {
        End::Done => None,
        End::Stopped(reason) => Some(reason),
    })
}
