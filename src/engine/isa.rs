//! The instruction set the step's loops run on, chosen once at run time.
//!
//! The hot loops of a step (the pair loop, the wall contacts, the belt, the two half kicks) are
//! compiled twice, for baseline x86-64 (SSE2) and for AVX2, by [`dispatched!`]; each call runs
//! the AVX2 copy when the CPU has AVX2. Both copies perform the same IEEE operations in the same
//! order, so they give the same bits: fused multiply-add is not enabled (and Rust never contracts
//! `a * b + c` into one without it), nothing is reassociated. The test
//! `tests/integration/isa.rs` runs both on one scenario and compares the crossings to the bit.
//! What AVX2 brings is its encoding and its wider registers: the loops over the disks (the belt,
//! the kicks) run four lanes to an instruction instead of two, and the pair loop's scalar code
//! needs fewer register moves (docs/guide/performance.md has the measurement).
//!
//! `BELTSIM_ISA=baseline` (or `avx2`) overrides the choice, for that test and for `bench`.
//! Not `-C target-cpu=native`: that ties a binary to the CPU it was built on. Not the
//! `multiversion` crate: it cannot be told to run the baseline copy on a CPU with AVX2.

use std::sync::OnceLock;

/// An instruction set the step's loops are compiled for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// x86-64's baseline (SSE2), and every other architecture's default.
    Baseline,
    /// AVX2 (x86-64), without FMA.
    Avx2,
}

impl Isa {
    pub fn name(self) -> &'static str {
        match self {
            Isa::Baseline => "baseline",
            Isa::Avx2 => "avx2",
        }
    }
}

/// The environment variable that overrides the detected instruction set.
pub const ENV: &str = "BELTSIM_ISA";

/// Whether this CPU runs AVX2.
pub fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The instruction set `BELTSIM_ISA` asks for (None when unset or empty), or the error naming
/// its value when it is not one this CPU runs. The CLI checks it before anything runs.
pub fn from_env() -> Result<Option<Isa>, String> {
    let Some(v) = std::env::var_os(ENV).filter(|v| !v.is_empty()) else {
        return Ok(None);
    };
    match v.to_str() {
        Some("baseline") => Ok(Some(Isa::Baseline)),
        Some("avx2") if has_avx2() => Ok(Some(Isa::Avx2)),
        Some("avx2") => Err(format!("{ENV} = \"avx2\": this CPU has no AVX2")),
        _ => Err(format!(
            "{ENV} = {v:?}: unknown instruction set, allowed \"baseline\", \"avx2\""
        )),
    }
}

/// The instruction set the step's loops run on: `BELTSIM_ISA`'s when it is valid, else AVX2
/// where the CPU has it. Decided once per process.
pub fn current() -> Isa {
    static CHOICE: OnceLock<Isa> = OnceLock::new();
    *CHOICE.get_or_init(|| match from_env() {
        Ok(Some(isa)) => isa,
        _ if has_avx2() => Isa::Avx2,
        _ => Isa::Baseline,
    })
}

/// A function whose body is compiled twice, for the baseline and for AVX2, the copy run chosen
/// by [`current`] at each call. The body is inlined into both copies, and so is every
/// `#[inline(always)]` function it calls (the contact and belt laws): a call it makes to a
/// function that is not inlined runs that function's baseline code.
///
/// The arguments must be plain names with types that need no lifetime of an enclosing impl.
#[macro_export]
macro_rules! dispatched {
    ($(#[$meta:meta])* $vis:vis fn $name:ident $(<$(const $c:ident: $ct:ty),*>)?
        ($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? $body:block) => {
        $(#[$meta])*
        #[allow(clippy::too_many_arguments)]
        $vis fn $name $(<$(const $c: $ct),*>)? ($($arg: $ty),*) $(-> $ret)? {
            #[inline(always)]
            #[allow(clippy::too_many_arguments)]
            fn body $(<$(const $c: $ct),*>)? ($($arg: $ty),*) $(-> $ret)? $body

            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2")]
            #[allow(clippy::too_many_arguments)]
            unsafe fn avx2 $(<$(const $c: $ct),*>)? ($($arg: $ty),*) $(-> $ret)? {
                body $(::<$($c),*>)? ($($arg),*)
            }

            #[cfg(target_arch = "x86_64")]
            if $crate::engine::isa::current() == $crate::engine::isa::Isa::Avx2 {
                // SAFETY: `current` is AVX2 only on a CPU that has it.
                return unsafe { avx2 $(::<$($c),*>)? ($($arg),*) };
            }
            body $(::<$($c),*>)? ($($arg),*)
        }
    };
}
