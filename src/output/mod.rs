//! Writers of results. Every file is written atomically (a temporary file renamed into place), so
//! a reader never sees half a file, and `summary.json` is written last: a directory without it
//! holds no finished run.

pub mod summary;
pub mod xyz;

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
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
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
