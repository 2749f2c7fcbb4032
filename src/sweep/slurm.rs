//! `sweep --emit-slurm`: a Slurm job array whose tasks run the sweep's shards.

use super::Sweep;
use crate::engine::EngineKind;
use anyhow::Context;
use std::path::{Path, PathBuf};

fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

/// Writes `out/sweep.slurm`, an array of `array` tasks (at most one per point), each running
/// one shard of the sweep with this binary and the `sweep` options `pass_on` (checkpoints, kept
/// crossings); returns the script's path and the number of tasks.
pub fn write_script(
    sweep: &Sweep,
    array: usize,
    out: &Path,
    engine: EngineKind,
    pass_on: &[String],
) -> anyhow::Result<(PathBuf, usize)> {
    if array == 0 {
        anyhow::bail!("--array = 0: out of range, allowed [1, number of points]");
    }
    let tasks = array.min(sweep.points.len());
    let exe = std::env::current_exe().context("cannot locate this binary for the Slurm script")?;
    let script = format!(
        "#!/bin/bash\n\
         # Slurm job array for sweep `{name}` ({points} points, {tasks} shards). Submit: sbatch {script}\n\
         # Each task runs one shard; results land in {out}/results.shard-I-of-{tasks}.jsonl, which\n\
         # `beltsim-rapier analyze {out}/results.shard-*.jsonl` reads together. A task that is\n\
         # killed resumes where it stopped when resubmitted.\n\
         #SBATCH --job-name=beltsim-{name}\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --output={out}/slurm-%A_%a.out\n\
         set -euo pipefail\n\
         exec {exe} sweep {sweep_file} --engine {engine} --shard \"${{SLURM_ARRAY_TASK_ID}}/{tasks}\" --jobs \"${{SLURM_CPUS_PER_TASK:-1}}\" --out {out}{extra}\n",
        name = sweep.name,
        points = sweep.points.len(),
        script = out.join("sweep.slurm").display(),
        last = tasks - 1,
        out = absolute(out).display(),
        exe = exe.display(),
        sweep_file = absolute(&sweep.path).display(),
        engine = engine.name(),
        extra = pass_on.iter().map(|a| format!(" {a}")).collect::<String>(),
    );
    let path = out.join("sweep.slurm");
    crate::files::write_atomic(&path, script.as_bytes())?;
    Ok((path, tasks))
}
