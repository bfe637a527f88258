//! Reading `.vf` files and the one atomic writer every output goes through
//! (temporary file in the same directory, `fsync`, rename, directory `fsync`).

use super::*;

fn io_err(op: &'static str, path: &Path) -> impl FnOnce(io::Error) -> StorageError {
    let path = path.to_path_buf();
    move |source| StorageError::Io { op, path, source }
}

static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Validate, encode and write a `.vf` file atomically
/// ([`write_bytes_atomic`]).
///
/// # Errors
/// [`VfFile::validate`] errors (nothing is written), or
/// [`StorageError::Io`] naming the file and the operation that failed.
pub fn write_atomic(path: &Path, file: &VfFile, precision: Precision) -> Result<(), StorageError> {
    file.validate()?;
    write_raw(path, &encode(file, precision))
}

/// Write `bytes` to `path` atomically: every file vfguide writes goes
/// through here.
///
/// The bytes go to a temporary file `.NAME.tmp-PID-N` in the same directory,
/// which is flushed to disk (`fsync`) and then renamed over `path`; on Unix
/// the directory is synced too, so the rename itself is durable. A crash,
/// power loss or Ctrl-C therefore leaves either the old file or the complete
/// new one at `path`, never a half-written one (at worst a stray temporary
/// file remains; on an error the temporary file is removed).
///
/// Bytes that start with the `.vf` [`MAGIC`] are a value function: they are
/// [`decode`]d first and refused unless valid, so no `NaN` (nor a `-inf`, a
/// corrupt header or an inconsistent table) reaches a value-table file
/// whichever way it was encoded; the error names the mode and node
/// ([`StorageError::NanInData`]). [`write_atomic`] validates before encoding
/// and skips this second check.
///
/// # Errors
/// [`StorageError::Io`] naming the file and the operation that failed, or
/// the [`decode`] error of an invalid `.vf` (nothing is written).
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<(), StorageError> {
    if bytes.starts_with(&MAGIC) {
        decode(bytes)?;
    }
    write_raw(path, bytes)
}

fn write_raw(path: &Path, bytes: &[u8]) -> Result<(), StorageError> {
    let name = path.file_name().ok_or_else(|| StorageError::Io {
        op: "write",
        path: path.to_path_buf(),
        source: io::Error::new(io::ErrorKind::InvalidInput, "the path does not name a file"),
    })?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = dir.join(format!(".{}.tmp-{}-{n}", name.to_string_lossy(), std::process::id()));
    let result = (|| {
        let mut f: File = OpenOptions::new().write(true).create_new(true).open(&tmp).map_err(io_err("create", &tmp))?;
        f.write_all(bytes).map_err(io_err("write", &tmp))?;
        f.sync_all().map_err(io_err("sync", &tmp))?;
        drop(f);
        fs::rename(&tmp, path).map_err(io_err("rename a temporary file onto", path))?;
        Ok(())
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
        return result;
    }
    #[cfg(unix)]
    if let Ok(d) = File::open(&dir) {
        // best effort: makes the rename itself durable
        let _ = d.sync_all();
    }
    Ok(())
}

/// Read and [`decode`] a `.vf` file.
///
/// # Errors
/// [`StorageError::Io`] with the path, or any [`decode`] error.
pub fn read(path: &Path) -> Result<VfFile, StorageError> {
    read_with_bound(path).map(|(file, _)| file)
}

/// Read and [`decode_with_bound`] a `.vf` file.
///
/// # Errors
/// [`StorageError::Io`] with the path, or any [`decode`] error.
pub fn read_with_bound(path: &Path) -> Result<(VfFile, StoredPrecision), StorageError> {
    let bytes = fs::read(path).map_err(|source| StorageError::Io { op: "read", path: path.to_path_buf(), source })?;
    decode_with_bound(&bytes)
}
