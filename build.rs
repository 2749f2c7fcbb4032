//! Gives the library `BELTSIM_SOURCE_DIGEST`: an FNV-1a digest of everything that decides what a
//! run computes (every file under `src/`, `Cargo.toml`, `Cargo.lock`, the compiler's `rustc -vV`).
//!
//! Why: the user's pack cache is kept per digest, so a pack settled by other code is never read
//! back as if this code had settled it. The crate's version alone did not change when the code
//! did, and a pack settled by older code made a run's result depend on what the machine's cache
//! held (the rapier mono fixture was made from such a pack; tests/fixtures/mono/README.md).

use std::path::{Path, PathBuf};

fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            files_under(&p, out);
        } else {
            out.push(p);
        }
    }
}

fn main() {
    let root = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let mut files = Vec::new();
    files_under(&root.join("src"), &mut files);
    files.push(root.join("Cargo.toml"));
    files.push(root.join("Cargo.lock"));
    // read_dir's order is the filesystem's: sorted, the digest is the same on every machine.
    files.sort();

    // FNV-1a, 64 bits, as `output::digest` (a build script cannot call the crate it builds).
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for f in &files {
        let rel = f.strip_prefix(&root).unwrap_or(f);
        eat(rel.to_string_lossy().replace('\\', "/").as_bytes());
        eat(&[0]);
        eat(&std::fs::read(f).unwrap_or_default());
        eat(&[0]);
    }
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    if let Ok(v) = std::process::Command::new(rustc).arg("-vV").output() {
        eat(&v.stdout);
    }
    println!("cargo:rustc-env=BELTSIM_SOURCE_DIGEST={h:016x}");
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=Cargo.toml");
    println!("cargo:rerun-if-changed=Cargo.lock");
}
