//! `beltsim-rapier bench`: particle-steps per second of an engine on a settled, packed system.

use crate::benchmark;
use crate::engine::EngineKind;

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Engine(s) to time; give it twice (or `--engine all`) to compare them in one run.
    #[arg(long, value_enum, default_values = ["rapier"])]
    pub engine: Vec<BenchEngine>,
    /// Number of disks N.
    #[arg(long, default_value_t = 2000)]
    pub disks: u32,
    /// Steps S to time (dt = 1e-4 sqrt(d/g)).
    #[arg(long, default_value_t = 2000)]
    pub steps: u64,
    /// Print one JSON object per engine on stdout.
    #[arg(long)]
    pub json: bool,
    /// Also time LAMMPS (the system's lmp) on the same settled pack, from its own loop time.
    #[arg(long)]
    pub lammps: bool,
    /// Sum the pair forces in canonical order, as runs with --checkpoint do.
    #[arg(long)]
    pub canonical_pairs: bool,
    /// MPI processes for LAMMPS (1: plain lmp, no mpirun).
    #[arg(long, default_value_t = 1, value_name = "P")]
    pub lammps_procs: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchEngine {
    Reference,
    Rapier,
    All,
}

pub fn execute(args: BenchArgs) -> anyhow::Result<()> {
    let mut kinds: Vec<EngineKind> = Vec::new();
    for e in &args.engine {
        let add: &[EngineKind] = match e {
            BenchEngine::Reference => &[EngineKind::Reference],
            BenchEngine::Rapier => &[EngineKind::Rapier],
            BenchEngine::All => &[EngineKind::Reference, EngineKind::Rapier],
        };
        for k in add {
            if !kinds.contains(k) {
                kinds.push(*k);
            }
        }
    }
    if args.disks < 10 {
        anyhow::bail!(
            "--disks = {}: out of range, allowed [10, 4294967295]",
            args.disks
        );
    }
    if args.steps == 0 {
        anyhow::bail!("--steps = 0: out of range, allowed [1, ...]");
    }
    let s = benchmark::scenario(args.disks);
    eprintln!(
        "settling {} disks (frame {} d wide, A = {} d, mu = {}) ...",
        args.disks, s.frame.width, s.barrier.aperture, s.belt.friction
    );
    let pack = benchmark::settled_pack(&s)?;
    let mut results = Vec::new();
    for kind in kinds {
        let c = args.canonical_pairs;
        let r = benchmark::time_engine_ordered(kind, &s, &pack, args.steps, false, c)?;
        // The stage split comes from a separate, shorter run, so that the timers do not tax
        // the headline figure.
        let split =
            benchmark::time_engine_ordered(kind, &s, &pack, (args.steps / 4).max(1), true, c)?;
        results.push((r.engine, r.particle_steps_per_second));
        if args.json {
            let mut v = serde_json::to_value(&r)?;
            v["stages"] = serde_json::to_value(split.stages)?;
            println!("{v}");
        } else {
            println!(
                "{:<9} N = {:>6} disks, {} steps in {:.3} s: {:.3e} particle-steps/s ({} contacts)",
                r.engine, r.disks, r.steps, r.seconds, r.particle_steps_per_second, r.contacts
            );
            if let Some(st) = split.stages {
                let total = st.neighbors + st.forces + st.integration;
                let pct = |x: f64| 100.0 * x / total;
                // The stages an engine can separate differ: rapier's step holds its own
                // integration, so its "rest" is the traffic into and out of rapier's bodies.
                let (first, last) = match kind {
                    EngineKind::Reference => ("neighbour list", "integration"),
                    EngineKind::Rapier => (
                        "rapier step (detection, bookkeeping, integration)",
                        "contact graph and state transfer",
                    ),
                };
                println!(
                    "          split: {first} {:.0} %, shared force pass {:.0} %, {last} {:.0} %",
                    pct(st.neighbors),
                    pct(st.forces),
                    pct(st.integration)
                );
            }
        }
    }
    if args.lammps {
        if args.lammps_procs == 0 {
            anyhow::bail!("--lammps-procs = 0: out of range, allowed [1, ...]");
        }
        let r = benchmark::time_lammps(&s, &pack, args.steps, args.lammps_procs)?;
        results.push((r.engine, r.particle_steps_per_second));
        if args.json {
            println!("{}", serde_json::to_value(&r)?);
        } else {
            println!(
                "{:<9} N = {:>6} disks, {} steps in {:.3} s (its loop time, {} MPI process{}): {:.3e} particle-steps/s",
                r.engine,
                r.disks,
                r.steps,
                r.seconds,
                args.lammps_procs,
                if args.lammps_procs == 1 { "" } else { "es" },
                r.particle_steps_per_second
            );
            if let Some(sec) = &r.lammps_sections {
                let parts: Vec<String> = sec.iter().map(|(k, p)| format!("{k} {p:.0} %")).collect();
                println!("          LAMMPS's split: {} (Modify: the belt's atom-style variables, walls, integration)", parts.join(", "));
            }
        }
    }
    if results.len() > 1 && !args.json {
        let (base, base_rate) = results[0];
        let ratios: Vec<String> = results[1..]
            .iter()
            .map(|(e, r)| format!("{base} / {e} = {:.2}", base_rate / r))
            .collect();
        println!("ratios    {}", ratios.join(", "));
    }
    Ok(())
}
