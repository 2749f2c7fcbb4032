//! The ground floor every layer writes files through: atomic and synced writes, digests, and
//! numbers for messages. It imports nothing of the crate, so any module may use it.

use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp.{}", std::process::id()));
    // A failed write (a full disk) leaves neither a temporary file nor a partial result.
    let result = write_synced(&tmp, bytes).and_then(|_| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Writes `bytes` to a new file at `path` and syncs it to the disk.
pub fn write_synced(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = std::fs::File::create(path)?;
    f.write_all(bytes)?;
    f.sync_all()
}

/// FNV-1a, 64 bits: a short, stable digest of a text, for file names and
/// ids (not for security).
pub fn digest(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The directory results go to: `out` if given, else the directory of the first input.
pub fn out_dir_or_inputs(
    out: &Option<std::path::PathBuf>,
    inputs: &[std::path::PathBuf],
) -> std::path::PathBuf {
    out.clone().unwrap_or_else(|| {
        inputs
            .first()
            .and_then(|f| f.parent())
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf()
    })
}

/// A number for a message: as written when short, in scientific notation when large or tiny
/// (1e308, not its 309 digits).
pub fn number(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..1e7).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Creates `dir` if need be and checks that a file can be written there, so that a run asked
/// to write its results into `dir` finds out before it simulates, not after. `what` names the
/// option for the message (`--out`).
pub fn check_writable_dir(what: &str, dir: &Path) -> Result<(), String> {
    let say = |doing: &str, e: std::io::Error| format!("{what} {}: {doing}: {e}", dir.display());
    std::fs::create_dir_all(dir).map_err(|e| say("cannot create the directory", e))?;
    let probe = dir.join(format!(".beltsim-write-test.{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| say("cannot write into it", e))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Checks that `file` can be written (its directory exists or can be made, and is writable),
/// without leaving anything behind.
pub fn check_writable_file(what: &str, file: &Path) -> Result<(), String> {
    let dir = file
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    check_writable_dir(&format!("{what} {}: its folder", file.display()), dir)
}
