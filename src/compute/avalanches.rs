//! The avalanches of a run in `run.mode = "avalanches"`: one record per avalanche (the flow
//! between an unclogging and the next clog) with its arch, their statistics (the summary's
//! `avalanches` object) and `avalanches.csv`.
//!
//! The size s of an avalanche is the number of disks that crossed between the perturbation that
//! started it and the clog that ended it. In 2-D silos the distribution of s has an exponential
//! tail (Zuriguel et al., PRE 71, 051303, 2005): each disk that passes clogs the outlet with a
//! probability p independent of the others, so n(s) ~ (1 - p)^s. [`tail_rate`] fits that tail.

use super::arch::{Arch, ArchDisk};
use serde::Serialize;
use std::fmt::Write as _;

/// What started an avalanche.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Cause {
    /// The aperture's opening (the settled pack's first flow: a transient, left out of the
    /// statistics).
    Opening,
    /// The jet (`clogging.perturbation = "jet"`).
    Jet,
    /// The belt reversal (`clogging.perturbation = "reversal"`).
    Reversal,
}

impl Cause {
    pub fn name(self) -> &'static str {
        match self {
            Cause::Opening => "opening",
            Cause::Jet => "jet",
            Cause::Reversal => "reversal",
        }
    }

    pub fn code(self) -> u8 {
        self as u8
    }

    pub fn from_name(name: &str) -> Option<Self> {
        [Cause::Opening, Cause::Jet, Cause::Reversal]
            .into_iter()
            .find(|c| c.name() == name)
    }

    pub fn from_code(c: u8) -> Option<Self> {
        [Cause::Opening, Cause::Jet, Cause::Reversal]
            .get(c as usize)
            .copied()
    }
}

/// One avalanche.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Avalanche {
    pub cause: Cause,
    /// Disks that crossed [disks].
    pub size: u64,
    /// When the perturbation that started it began (0: the opening) [sqrt(d/g)].
    pub t_start: f64,
    /// When its last disk crossed: the outlet has been clogged since [sqrt(d/g)].
    pub t_clog: f64,
    /// Perturbations before this one that let no disk through.
    pub retries: u32,
    /// The arch found at the clog (none: no chain of touching disks spans the outlet).
    pub arch: Option<Arch>,
}

impl Avalanche {
    /// t_clog - t_start [sqrt(d/g)].
    pub fn duration(&self) -> f64 {
        self.t_clog - self.t_start
    }

    /// size / duration [disks / sqrt(d/g)].
    pub fn flow_rate(&self) -> f64 {
        self.size as f64 / self.duration()
    }
}

/// The summary's `avalanches` object: over the avalanches started by a perturbation (the
/// opening's is a transient of the settled pack). A statistic that needs more avalanches than
/// there are is null.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct AvalancheSummary {
    /// Avalanches recorded after a perturbation.
    pub count: usize,
    /// Mean size <s> [disks] and its standard error.
    pub mean_size: Option<f64>,
    pub mean_size_err: Option<f64>,
    /// Standard deviation of s [disks].
    pub std_size: Option<f64>,
    /// The rate λ of the exponential tail n(s) ~ exp(-λ s) [1/disk] and its standard error
    /// ([`tail_rate`]), fitted on the sizes from `tail_threshold` on.
    pub tail_rate: Option<f64>,
    pub tail_rate_err: Option<f64>,
    pub tail_threshold: Option<u64>,
    /// The probability that a disk passing the outlet clogs it, K / (K + sum s), the
    /// maximum-likelihood p of a geometric distribution of sizes [1/disk].
    pub clog_probability: Option<f64>,
    /// Mean number of disks in the arches found [disks], and the arches found.
    pub mean_arch_disks: Option<f64>,
    pub arches: usize,
    /// Mean span and height of the arches [d].
    pub mean_arch_span: Option<f64>,
    pub mean_arch_height: Option<f64>,
    /// Correlation of consecutive sizes (s_k, s_k+1): near 0 when the perturbation leaves no
    /// memory of the last avalanche.
    pub size_correlation: Option<f64>,
    /// Perturbations that let no disk through, in all.
    pub retries: u64,
    /// The opening's avalanche [disks], when the run recorded it.
    pub opening_size: Option<u64>,
}

fn mean(x: &[f64]) -> Option<f64> {
    (!x.is_empty()).then(|| x.iter().sum::<f64>() / x.len() as f64)
}

fn std_dev(x: &[f64]) -> Option<f64> {
    let m = mean(x)?;
    (x.len() >= 2)
        .then(|| (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt())
}

/// Pearson's correlation of consecutive values.
fn lag_one_correlation(x: &[f64]) -> Option<f64> {
    if x.len() < 3 {
        return None;
    }
    let (a, b) = (&x[..x.len() - 1], &x[1..]);
    let (ma, mb) = (mean(a)?, mean(b)?);
    let cov: f64 = a.iter().zip(b).map(|(u, v)| (u - ma) * (v - mb)).sum();
    let va: f64 = a.iter().map(|u| (u - ma).powi(2)).sum();
    let vb: f64 = b.iter().map(|v| (v - mb).powi(2)).sum();
    (va > 0.0 && vb > 0.0).then(|| cov / (va * vb).sqrt())
}

/// The fitted exponential tail of a size distribution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tail {
    /// λ of n(s) ~ exp(-λ s) [1/disk].
    pub rate: f64,
    pub rate_err: f64,
    /// The smallest size fitted [disks].
    pub threshold: u64,
    /// Sizes fitted.
    pub n: usize,
}

/// The maximum-likelihood rate of the exponential tail of integer `sizes`, fitted on those from
/// the median on (the distribution's head departs from the exponential in silos, Zuriguel et
/// al. 2005). Sizes of a discrete exponential (geometric) law P(s) ∝ q^s above a threshold s0
/// have an excess s - s0 of mean m = q / (1 - q), so q = m / (1 + m) and λ = -ln q = ln(1 + 1/m);
/// the Fisher information of n excesses, n / (q (1 - q)^2), gives σ_λ = (1 - q) / sqrt(n q)
/// (→ λ / sqrt(n) for a slow decay). None with fewer than 2 sizes or no spread above s0.
pub fn tail_rate(sizes: &[u64]) -> Option<Tail> {
    if sizes.len() < 2 {
        return None;
    }
    let mut sorted = sizes.to_vec();
    sorted.sort_unstable();
    let threshold = sorted[(sorted.len() - 1) / 2];
    let excess: Vec<f64> = sorted
        .iter()
        .filter(|&&s| s >= threshold)
        .map(|&s| (s - threshold) as f64)
        .collect();
    let m = mean(&excess)?;
    if m <= 0.0 {
        return None;
    }
    let q = m / (1.0 + m);
    let n = excess.len();
    Some(Tail {
        rate: (1.0 + 1.0 / m).ln(),
        rate_err: (1.0 - q) / (n as f64 * q).sqrt(),
        threshold,
        n,
    })
}

/// The statistics of `avalanches` (the summary's `avalanches` object).
pub fn summarize(avalanches: &[Avalanche]) -> AvalancheSummary {
    let after: Vec<&Avalanche> = avalanches
        .iter()
        .filter(|a| a.cause != Cause::Opening)
        .collect();
    let sizes: Vec<u64> = after.iter().map(|a| a.size).collect();
    let s: Vec<f64> = sizes.iter().map(|&v| v as f64).collect();
    let arches: Vec<&Arch> = after.iter().filter_map(|a| a.arch.as_ref()).collect();
    let of_arches =
        |f: &dyn Fn(&Arch) -> f64| mean(&arches.iter().map(|a| f(a)).collect::<Vec<_>>());
    let tail = tail_rate(&sizes);
    let total: f64 = s.iter().sum();
    AvalancheSummary {
        count: after.len(),
        mean_size: mean(&s),
        mean_size_err: std_dev(&s).map(|d| d / (s.len() as f64).sqrt()),
        std_size: std_dev(&s),
        tail_rate: tail.map(|t| t.rate),
        tail_rate_err: tail.map(|t| t.rate_err),
        tail_threshold: tail.map(|t| t.threshold),
        clog_probability: (!s.is_empty()).then(|| s.len() as f64 / (s.len() as f64 + total)),
        mean_arch_disks: of_arches(&|a| a.disks.len() as f64),
        arches: arches.len(),
        mean_arch_span: of_arches(&|a| a.span),
        mean_arch_height: of_arches(&|a| a.height),
        size_correlation: lag_one_correlation(&s),
        retries: avalanches.iter().map(|a| a.retries as u64).sum(),
        opening_size: avalanches
            .iter()
            .find(|a| a.cause == Cause::Opening)
            .map(|a| a.size),
    }
}

/// The columns of `avalanches.csv`.
pub const CSV_HEADER: &str =
    "index,cause,size,t_start,t_clog,duration,flow_rate,retries,arch_disks,arch_span,arch_height,arch";

/// `avalanches.csv`: one row per avalanche, times in sqrt(d/g), flow rate in disks per
/// sqrt(d/g), span and height in d; `arch` lists its disks as `id x y r` separated by `;`
/// (empty, with `arch_disks` = 0, when no arch was found).
pub fn csv(avalanches: &[Avalanche]) -> String {
    let mut o = format!("{CSV_HEADER}\n");
    for (k, a) in avalanches.iter().enumerate() {
        let (n, span, height, disks) = match &a.arch {
            Some(arch) => (
                arch.disks.len(),
                arch.span.to_string(),
                arch.height.to_string(),
                arch.disks
                    .iter()
                    .map(|d| format!("{} {} {} {}", d.id, d.x, d.y, d.r))
                    .collect::<Vec<_>>()
                    .join(";"),
            ),
            None => (0, String::new(), String::new(), String::new()),
        };
        let _ = writeln!(
            o,
            "{k},{},{},{},{},{},{},{},{n},{span},{height},{disks}",
            a.cause.name(),
            a.size,
            a.t_start,
            a.t_clog,
            a.duration(),
            a.flow_rate(),
            a.retries
        );
    }
    o
}

/// The avalanches of an `avalanches.csv` text, as [`csv`] wrote them: the inverse of [`csv`],
/// to the bit (the numbers are written in their shortest form that reads back exactly). The
/// columns are found by name; `duration` and `flow_rate` are derived, so not read.
pub fn parse_csv(text: &str) -> Result<Vec<Avalanche>, String> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or("empty file")?.split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or(format!("no column `{name}`"))
    };
    let [cause, size, t_start, t_clog, retries, span, height, arch] = [
        "cause",
        "size",
        "t_start",
        "t_clog",
        "retries",
        "arch_span",
        "arch_height",
        "arch",
    ]
    .map(col);
    let (cause, size, t_start, t_clog) = (cause?, size?, t_start?, t_clog?);
    let (retries, span, height, arch) = (retries?, span?, height?, arch?);
    let mut out = Vec::new();
    for (n, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let bad = |what: &str| format!("line {}: {what}", n + 2);
        let get = |k: usize| f.get(k).copied().ok_or_else(|| bad("too few fields"));
        let num = |t: &str| {
            t.parse::<f64>()
                .map_err(|_| bad(&format!("`{t}` is not a number")))
        };
        let count = |k: usize, what: &str| {
            let t = get(k)?;
            t.parse::<u64>()
                .map_err(|_| bad(&format!("{what} `{t}` is not a count")))
        };
        let arch = match get(arch)? {
            "" => None,
            list => Some(Arch {
                disks: list
                    .split(';')
                    .map(|d| match d.split(' ').collect::<Vec<_>>()[..] {
                        [id, x, y, r] => Ok(ArchDisk {
                            id: id.parse().map_err(|_| bad("an arch disk's id"))?,
                            x: num(x)?,
                            y: num(y)?,
                            r: num(r)?,
                        }),
                        _ => Err(bad("an arch disk is not `id x y r`")),
                    })
                    .collect::<Result<_, String>>()?,
                span: num(get(span)?)?,
                height: num(get(height)?)?,
            }),
        };
        let c = get(cause)?;
        out.push(Avalanche {
            cause: Cause::from_name(c).ok_or_else(|| bad(&format!("cause `{c}`")))?,
            size: count(size, "size")?,
            t_start: num(get(t_start)?)?,
            t_clog: num(get(t_clog)?)?,
            retries: count(retries, "retries")? as u32,
            arch,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::samples::{geometric, jet_avalanches};

    /// Geometric sizes s >= 0 with P(s) ∝ exp(-λ s): s = floor(E / λ), E ~ Exp(1).
    #[test]
    fn the_tail_estimator_recovers_a_known_rate_within_its_error() {
        for (rate, seed) in [(0.05, 1), (0.2, 2), (1.0, 3)] {
            let sizes = geometric(rate, 2000, seed);
            let t = tail_rate(&sizes).unwrap();
            // Four standard errors: a false alarm once in about 16 000 fits.
            assert!(
                (t.rate - rate).abs() < 4.0 * t.rate_err,
                "λ = {rate}: fitted {} ± {}",
                t.rate,
                t.rate_err
            );
            // The error is that of n exponential excesses: about λ / sqrt(n) for a slow decay.
            let rough = rate / (t.n as f64).sqrt();
            assert!(t.rate_err < 2.0 * rough && t.rate_err > 0.3 * rough);
        }
    }

    #[test]
    fn the_tail_error_is_the_spread_of_the_fits() {
        // Over 200 samples of 200 sizes, the fitted rates scatter as the stated error says.
        let rate = 0.1;
        let fits: Vec<Tail> = (0..200)
            .map(|k| tail_rate(&geometric(rate, 200, 100 + k)).unwrap())
            .collect();
        let r: Vec<f64> = fits.iter().map(|t| t.rate).collect();
        let spread = std_dev(&r).unwrap();
        let stated = mean(&fits.iter().map(|t| t.rate_err).collect::<Vec<_>>()).unwrap();
        // The spread of 200 values is known to about 1/sqrt(2 * 199) = 5 %: 25 % is 5 sigma.
        assert!(
            (spread / stated - 1.0).abs() < 0.25,
            "spread {spread}, stated {stated}"
        );
    }

    #[test]
    fn the_clog_probability_of_geometric_sizes_is_their_parameter() {
        // Each disk clogs with p = 1 - exp(-λ): P(s) = (1 - p)^s p for s >= 0 disks through.
        let rate: f64 = 0.1;
        let sizes = geometric(rate, 4000, 7);
        let s = summarize(&jet_avalanches(&sizes));
        // K / (K + sum s) is p's maximum-likelihood estimate, of relative error about
        // sqrt((1 - p) / K) < 1/sqrt(K).
        let expected = 1.0 - (-rate).exp();
        let got = s.clog_probability.unwrap();
        assert!(
            (got / expected - 1.0).abs() < 4.0 / (4000f64).sqrt(),
            "{got} vs {expected}"
        );
        assert_eq!(s.count, 4000);
        assert!(s.size_correlation.unwrap().abs() < 4.0 / (4000f64).sqrt());
    }

    #[test]
    fn a_written_csv_reads_back_to_the_bit() {
        let arch = Arch {
            disks: vec![
                ArchDisk {
                    id: 7,
                    x: 0.1 + 0.2,
                    y: 1.0 / 3.0,
                    r: 0.5,
                },
                ArchDisk {
                    id: 12,
                    x: -2.0f64.sqrt(),
                    y: 1e-17,
                    r: 0.55,
                },
            ],
            span: std::f64::consts::PI,
            height: 2.0 / 3.0,
        };
        let list = vec![
            Avalanche {
                cause: Cause::Opening,
                size: 40,
                t_start: 0.0,
                t_clog: 12.3456789012345,
                retries: 0,
                arch: Some(arch),
            },
            Avalanche {
                cause: Cause::Reversal,
                size: 1,
                t_start: 30.0001,
                t_clog: 31.0 / 7.0 + 30.0,
                retries: 3,
                arch: None,
            },
        ];
        assert_eq!(parse_csv(&csv(&list)).unwrap(), list);
        let text = csv(&list).replace(",reversal,", ",storm,");
        assert!(parse_csv(&text).unwrap_err().contains("cause `storm`"));
    }
}
