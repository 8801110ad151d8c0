//! The file under an MCAP log writer: written only at chunk boundaries, in
//! whole, already-patched pieces, so a writer killed at any moment leaves a
//! prefix of the finished file.
//!
//! The `mcap` writer streams a chunk behind a placeholder header and, when the
//! chunk closes, seeks back to patch the header: first the record length, then
//! the chunk header (separate writes). Under a plain `BufWriter<File>` those
//! writes reach the file one by one, and a SIGKILL between them leaves a chunk
//! whose length says "complete" while its header is still the placeholder
//! (times 0, sizes `u64::MAX`): a record that is neither complete nor visibly
//! cut, which `tests/log_crash.rs` caught (its trial failures in CI). Here
//! every write and seek lands in memory, patches included, and [`Write::flush`]
//! (which the `mcap` writer calls right after closing a chunk) appends the
//! staged bytes to the file in one `write_all`. Whatever the moment of a kill,
//! the file holds bytes of the finished file in order: complete records, then
//! at most one record cut short by the end of the file.
//!
//! Memory: one chunk (`LogSetup::chunk_seconds` of log) is staged at a time.

use std::fs::File;
use std::io::{self, Seek, SeekFrom, Write};

/// A file written through an in-memory stage (module documentation).
#[derive(Debug)]
pub struct StagedFile {
    file: File,
    /// Bytes not yet in the file; `stage[0]` belongs at file offset `base`.
    stage: Vec<u8>,
    /// File offset of the first staged byte (= bytes already in the file).
    base: u64,
    /// The writer's position (`base <= pos`).
    pos: u64,
}

impl StagedFile {
    /// Stages writes to `file`, which must be empty (just created).
    pub fn new(file: File) -> Self {
        Self {
            file,
            stage: Vec::with_capacity(1 << 16),
            base: 0,
            pos: 0,
        }
    }

    fn end(&self) -> u64 {
        self.base + self.stage.len() as u64
    }
}

impl Write for StagedFile {
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        // `pos` lies in `base..=end()` (see `seek`), so `at` is in the stage.
        let at = usize::try_from(self.pos - self.base)
            .map_err(|_| io::Error::new(io::ErrorKind::OutOfMemory, "stage too large"))?;
        let overlap = data.len().min(self.stage.len() - at);
        self.stage[at..at + overlap].copy_from_slice(&data[..overlap]);
        self.stage.extend_from_slice(&data[overlap..]);
        self.pos += data.len() as u64;
        Ok(data.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        self.file.write_all(&self.stage)?;
        self.base = self.end();
        self.stage.clear();
        self.pos = self.pos.max(self.base);
        Ok(())
    }
}

impl Seek for StagedFile {
    fn seek(&mut self, to: SeekFrom) -> io::Result<u64> {
        let target = match to {
            SeekFrom::Start(n) => Some(n),
            SeekFrom::End(d) => self.end().checked_add_signed(d),
            SeekFrom::Current(d) => self.pos.checked_add_signed(d),
        };
        match target {
            Some(t) if (self.base..=self.end()).contains(&t) => {
                self.pos = t;
                Ok(t)
            }
            _ => Err(io::Error::new(
                io::ErrorKind::Unsupported,
                format!(
                    "seek to {target:?} outside the staged bytes {}..={} (already in the file)",
                    self.base,
                    self.end()
                ),
            )),
        }
    }
}

impl Drop for StagedFile {
    /// Writes what is staged (as `BufWriter` does on drop; errors are lost,
    /// call [`Write::flush`] to see them).
    fn drop(&mut self) {
        let _ = self.flush();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Staged writes, seeks and patches give the same bytes as the same
    /// operations on an in-memory cursor, and nothing reaches the file before
    /// a flush.
    #[test]
    fn staged_writes_match_a_cursor_and_wait_for_flush() {
        let path = std::env::temp_dir().join(format!("sqd-staged-{}", std::process::id()));
        let mut staged = StagedFile::new(File::create(&path).unwrap());
        let mut cursor = io::Cursor::new(Vec::new());
        for w in [&mut staged as &mut dyn WriteSeek, &mut cursor] {
            w.write_all(b"header..").unwrap();
            let mark = w.stream_position().unwrap();
            w.write_all(&[0xff; 8]).unwrap(); // placeholder
            w.write_all(b"chunk data").unwrap();
            w.seek(SeekFrom::Start(mark)).unwrap();
            w.write_all(&18u64.to_le_bytes()).unwrap(); // the patch
            w.seek(SeekFrom::End(0)).unwrap();
            w.write_all(b"index").unwrap();
        }
        assert_eq!(std::fs::read(&path).unwrap(), b"", "nothing before flush");
        staged.flush().unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), cursor.get_ref().as_slice());
        // The flushed bytes cannot be patched any more.
        assert!(staged.seek(SeekFrom::Start(0)).is_err());
        staged.write_all(b"tail").unwrap();
        drop(staged);
        let mut want = cursor.into_inner();
        want.extend_from_slice(b"tail");
        assert_eq!(std::fs::read(&path).unwrap(), want, "drop flushes");
        std::fs::remove_file(&path).ok();
    }

    trait WriteSeek: Write + Seek {}
    impl<T: Write + Seek> WriteSeek for T {}
}
