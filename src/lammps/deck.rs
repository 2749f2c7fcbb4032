//! The LAMMPS input deck and data file for a scenario (`export lammps`).
//!
//! The deck runs the same protocol as [`crate::protocol`]: the same placement (our
//! [`placement::place`] with the same seed, written to a `read_data` file), settling against the
//! closed barrier at `settle.velocity` for at least the time a free disk needs to cross the frame
//! and then until the kinetic energy per disk is below `settle.kinetic_energy` (checked every
//! [`protocol::CHECK_INTERVAL`], as ours), opening, the discharge at `belt.velocity` with removal
//! `run.removal_distance` below the barrier, and the stops (`measure.min_pile`, `run.max_crossings`,
//! `run.max_time`). A band dump around the barrier plane lets [`super::import`] rebuild the
//! crossings.

use super::LammpsError;
use crate::geometry::{Geometry, Wall};
use crate::physics::{units, DampingMass, NormalDamping, TangentialModel, Vec2};
use crate::protocol;
use crate::protocol::placement;
use crate::scenario::Scenario;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The deck's input script.
pub const INPUT: &str = "in.beltsim";
/// The initial placement, a `read_data` file.
pub const DATA: &str = "data.beltsim";
/// The scenario the deck was made from (what the importer measures with).
pub const SCENARIO: &str = "scenario.json";
/// The band dump around the barrier plane, written by LAMMPS.
pub const DUMP: &str = "dump.crossings";
/// The settled pack (id x y vx vy diameter), written by LAMMPS just before the opening: the
/// importer measures its order (psi_6) from it.
pub const SETTLED: &str = "settled.beltsim";
/// The log, written by LAMMPS.
pub const LOG: &str = "log.lammps";

/// Steps between two checks of the whole system (settling, removal, stops): our protocol's
/// [`protocol::CHECK_INTERVAL`].
pub fn check_every(dt: f64) -> u64 {
    protocol::check_every(dt)
}

/// Steps between two dump frames. A disk at belt speed moves at most 0.02 d between frames and
/// at most 0.01 sqrt(d/g) passes: the crossing time is interpolated between the two frames
/// around the plane, so its error is far below K dt, and the velocity at the crossing (which
/// decides "reached v" within eps = 1 %) is read within 0.01 sqrt(d/g) of the crossing.
pub fn dump_every(s: &Scenario) -> u64 {
    let dt = s.time.dt;
    let by_time = (0.01 / dt).floor();
    let by_travel = (0.02 / (s.belt.velocity * dt)).floor();
    (by_time.min(by_travel) as u64).max(1)
}

/// Half-height of the dumped band around the barrier plane [d]: wide enough that every disk
/// slower than ten times the belt speed (at v = 6; faster at lower v) is seen on both sides.
pub const BAND: f64 = 0.25;

/// What `export` wrote.
#[derive(Clone, Debug)]
pub struct Export {
    pub dir: PathBuf,
    pub input: PathBuf,
    pub walls: usize,
    pub dump_every: u64,
}

/// One wall as a LAMMPS region.
struct RegionWall {
    /// `region` arguments after the id.
    spec: String,
    label: String,
}

/// A wall as a LAMMPS region, or an error naming the primitive LAMMPS cannot express here.
fn region(w: &Wall, label: &str) -> Result<RegionWall, LammpsError> {
    let refuse = |what: &str| LammpsError::Unsupported {
        what: format!("{label} is {what}"),
    };
    match w {
        // A zero-thickness block is the segment itself: the nearest point of a block seen from
        // outside is the clamped point, so its ends are the segment's rounded corners.
        Wall::Segment(s) => {
            let horizontal = (s.a.y - s.b.y).abs() < 1e-12;
            let vertical = (s.a.x - s.b.x).abs() < 1e-12;
            if !(horizontal || vertical) {
                return Err(refuse(&format!(
                    "a slanted segment ({:.3}, {:.3}) – ({:.3}, {:.3})",
                    s.a.x, s.a.y, s.b.x, s.b.y
                )));
            }
            Ok(RegionWall {
                spec: format!(
                    "block {} {} {} {} -0.5 0.5 side out units box",
                    g(s.a.x.min(s.b.x)),
                    g(s.a.x.max(s.b.x)),
                    g(s.a.y.min(s.b.y)),
                    g(s.a.y.max(s.b.y))
                ),
                label: format!(
                    "segment ({}, {}) – ({}, {})",
                    g(s.a.x),
                    g(s.a.y),
                    g(s.b.x),
                    g(s.b.y)
                ),
            })
        }
        Wall::Circle(c) => Ok(RegionWall {
            spec: format!(
                "cylinder z {} {} {} -0.5 0.5 side out units box",
                g(c.center.x),
                g(c.center.y),
                g(c.radius)
            ),
            label: format!(
                "circle at ({}, {}), radius {}",
                g(c.center.x),
                g(c.center.y),
                g(c.radius)
            ),
        }),
        Wall::Arc(_) => Err(refuse("an arc")),
        Wall::Polygon(p) => match axis_aligned_box(&p.points) {
            // A solid rectangle (a thick barrier's block) is a block region seen from outside.
            Some((lo, hi)) => Ok(RegionWall {
                spec: format!(
                    "block {} {} {} {} -0.5 0.5 side out units box",
                    g(lo.x),
                    g(hi.x),
                    g(lo.y),
                    g(hi.y)
                ),
                label: format!(
                    "rectangle ({}, {}) – ({}, {})",
                    g(lo.x),
                    g(lo.y),
                    g(hi.x),
                    g(hi.y)
                ),
            }),
            None => Err(refuse("a polygon other than an axis-aligned rectangle")),
        },
    }
}

/// The corners (min, max) of a polygon that is an axis-aligned rectangle.
fn axis_aligned_box(points: &[Vec2]) -> Option<(Vec2, Vec2)> {
    if points.len() != 4 {
        return None;
    }
    let lo = points.iter().fold(points[0], |m, p| m.inf(p));
    let hi = points.iter().fold(points[0], |m, p| m.sup(p));
    let on_corner = |p: &Vec2| (p.x == lo.x || p.x == hi.x) && (p.y == lo.y || p.y == hi.y);
    points.iter().all(on_corner).then_some((lo, hi))
}

/// A number as LAMMPS reads it back exactly (shortest round-trip form).
fn g(x: f64) -> String {
    let s = format!("{x:?}");
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

/// Where the barrier line is: every outlet on one horizontal line with the frame above it.
fn exit_line(geo: &Geometry) -> Result<f64, LammpsError> {
    let y0 = geo.outlets[0].span.a.y;
    for e in &geo.outlets {
        let flat = (e.span.a.y - y0).abs() < 1e-12 && (e.span.b.y - y0).abs() < 1e-12;
        if !flat || (e.inward.y - 1.0).abs() > 1e-12 {
            return Err(LammpsError::Unsupported {
                what: format!(
                    "outlet \"{}\" is not on the horizontal line y = {} with the frame above it \
                     (the deck counts and removes disks by their height)",
                    e.name,
                    g(y0)
                ),
            });
        }
    }
    if (geo.belt_direction.y + 1.0).abs() > 1e-12 {
        return Err(LammpsError::Unsupported {
            what: "a belt that does not move along -y".into(),
        });
    }
    Ok(y0)
}

/// Checks that the scenario has a LAMMPS equivalent; the error names the key.
fn check_expressible(s: &Scenario) -> Result<(), LammpsError> {
    if s.run.mode.refills() {
        let mode = serde_json::to_string(&s.run.mode).unwrap_or_default();
        return Err(LammpsError::Unsupported {
            what: format!(
                "run.mode = {mode} (the deck has no re-insertion at the back; use \"discharge\")"
            ),
        });
    }
    if s.contact.tangential == TangentialModel::PaperSign {
        return Err(LammpsError::Unsupported {
            what: "contact.tangential = \"paper_sign\" (gran/hooke/history rescales the shear history: use \"rescale\")"
                .into(),
        });
    }
    if s.contact.damping == NormalDamping::LimitDamping {
        // The pair style takes `limit_damping`, but fix wall/gran/region of the LAMMPS that
        // Debian ships (29 Sep 2021) refuses it, so disk–wall contacts could not clip.
        return Err(LammpsError::Unsupported {
            what: "contact.damping = \"limit_damping\" (fix wall/gran/region of LAMMPS 29Sep2021, Debian 12's, \
                   has no limit_damping keyword, so the walls could not clip; use \"linear\", LAMMPS's default and ours)"
                .into(),
        });
    }
    if s.contact.damping_mass == DampingMass::Constant && !s.disks.size.is_mono() {
        return Err(LammpsError::Unsupported {
            what: "contact.damping_mass = \"constant\" with disks of several sizes (gran/hooke/history and \
                   fix wall/gran/region multiply the damping by each contact's effective mass, so one damping for \
                   every pair of unequal disks cannot be given; use \"effective\", the default, which they express exactly)"
                .into(),
        });
    }
    if s.belt.spin != crate::physics::BeltSpin::Free {
        return Err(LammpsError::Unsupported {
            what: "belt.spin = \"braked\" (LAMMPS has no per-atom torque fix to brake each disk's spin by \
                   the belt; export with the default belt.spin = \"free\")"
                .into(),
        });
    }
    if s.belt.shear_spring {
        return Err(LammpsError::Unsupported {
            what: "belt.shear_spring = true (LAMMPS cannot integrate the per-disk 2-D belt shear spring; \
                   export with --set belt.shear_spring=false, the capped dashpot the deck applies, and compare \
                   with our engines run the same way)"
                .into(),
        });
    }
    Ok(())
}

/// Writes the deck, the data file and the scenario into `dir`.
pub fn export(s: &Scenario, dir: &Path) -> Result<Export, LammpsError> {
    write_deck(s, dir, None)
}

/// A timing deck for `bench`: the disks of `pack` (positions, velocities, spins) with the aperture
/// open and the belt at `belt.velocity`, stepped `steps` times; nothing else (no dump).
pub struct Bench<'a> {
    pub pack: &'a [crate::engine::NewDisk],
    pub steps: u64,
}

/// Writes the timing deck of [`Bench`] into `dir`.
pub fn export_bench(s: &Scenario, dir: &Path, bench: Bench) -> Result<Export, LammpsError> {
    write_deck(s, dir, Some(bench))
}

/// Everything the sections of a deck are written from: the scenario's numbers in LAMMPS's terms.
struct Deck<'a> {
    s: &'a Scenario,
    bench: Option<Bench<'a>>,
    /// Walls present throughout, walls that close the aperture, walls that appear when it opens.
    common: Vec<RegionWall>,
    closing: Vec<RegionWall>,
    opening: Vec<RegionWall>,
    disks: Vec<crate::engine::NewDisk>,
    /// The barrier plane's y [d].
    y0: f64,
    dt: f64,
    /// Steps between two checks of the whole system, and between two dump frames.
    every: u64,
    k_dump: u64,
    /// Belt speed while settling (the discharge's in a timing deck) and while discharging.
    v_s: f64,
    v: f64,
    min_settle_steps: u64,
    max_settle_checks: u64,
    max_steps: u64,
    /// The box's lower edge, and the outlets' extent in x [d].
    y_lo: f64,
    x_lo: f64,
    x_hi: f64,
}

// gran/hooke/history multiplies its damping coefficients by the pair's effective mass:
// F_n = k_n xi - m_eff gamma_n v_n. Ours are per contact, so they are divided by m_eff:
// m/2 between two disks, m against a wall (infinite mass).
const M_EFF_DISK_DISK: f64 = 0.5 * units::MASS;
const M_EFF_DISK_WALL: f64 = units::MASS;

/// LAMMPS's damping coefficient (per unit effective mass) for ours, `gamma`, between two disks
/// (`wall` false) or against a wall: ours divided by the m_eff it is given for, or, under
/// `per_unit_mass`, ours as it is (it already is per unit effective mass). `constant` is the
/// same as `effective` for equal disks (the only case the deck accepts it).
fn lammps_damping(law: &crate::physics::ContactLaw, gamma: f64, wall: bool) -> f64 {
    match law.damping_mass {
        DampingMass::PerUnitMass => gamma / units::MASS,
        DampingMass::Effective | DampingMass::Constant => {
            gamma
                / if wall {
                    M_EFF_DISK_WALL
                } else {
                    M_EFF_DISK_DISK
                }
        }
    }
}

/// The walls as LAMMPS regions: (throughout, closing the aperture, appearing when it opens).
type WallSets = (Vec<RegionWall>, Vec<RegionWall>, Vec<RegionWall>);

fn wall_sets(s: &Scenario, bench: bool) -> Result<WallSets, LammpsError> {
    let geo = s.geometry();
    let plan = s.geometry_plan();
    let label_of = |w: &Wall| -> String {
        match plan.geometry.open.iter().position(|o| o == w) {
            Some(k) => format!(
                "wall {k} of the open geometry ({} from `{}`)",
                plan.origins[k].label, plan.origins[k].key
            ),
            None => "the wall that closes the aperture while settling".to_string(),
        }
    };
    let (common, closing, opening): (Vec<&Wall>, Vec<&Wall>, Vec<&Wall>) = if bench {
        (geo.open.iter().collect(), vec![], vec![])
    } else {
        (
            geo.closed.iter().filter(|w| geo.open.contains(w)).collect(),
            geo.closed
                .iter()
                .filter(|w| !geo.open.contains(w))
                .collect(),
            geo.open
                .iter()
                .filter(|w| !geo.closed.contains(w))
                .collect(),
        )
    };
    let to_regions = |ws: &[&Wall]| -> Result<Vec<RegionWall>, LammpsError> {
        ws.iter().map(|w| region(w, &label_of(w))).collect()
    };
    Ok((
        to_regions(&common)?,
        to_regions(&closing)?,
        to_regions(&opening)?,
    ))
}

impl<'a> Deck<'a> {
    fn new(s: &'a Scenario, bench: Option<Bench<'a>>) -> Result<Self, LammpsError> {
        check_expressible(s)?;
        let geo = s.geometry();
        let (common, closing, opening) = wall_sets(s, bench.is_some())?;
        let y0 = exit_line(&geo)?;
        let disks = match &bench {
            Some(b) => b.pack.to_vec(),
            None => placement::place(&s.diameters(), geo.placement, &geo.closed, s.seed)
                .map_err(|e| LammpsError::Placement(e.to_string()))?,
        };
        let dt = s.time.dt;
        let every = protocol::check_every(dt);
        let v = s.belt.velocity;
        let v_s = if bench.is_some() {
            v
        } else {
            s.settle.velocity
        };
        // Our protocol checks at multiples of `every` steps, the first at or past the time a free
        // disk needs to cross the frame.
        let crossing_time = protocol::free_crossing_time(s, v_s);
        let min_settle_steps = ((crossing_time / dt / every as f64).ceil() as u64).max(1) * every;
        let max_settle_checks =
            ((s.settle.max_time / dt) as u64).saturating_sub(min_settle_steps) / every;
        // Disks travel at most ~2 v_max between removal checks below the barrier: the box reaches
        // far enough below the removal line that none is lost before it is removed.
        let y_lo = y0 - s.run.removal_distance - 2.0 - 2.0 * v.max(v_s) * every as f64 * dt;
        let (x_lo, x_hi) =
            geo.outlets
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), e| {
                    (
                        lo.min(e.span.a.x.min(e.span.b.x)),
                        hi.max(e.span.a.x.max(e.span.b.x)),
                    )
                });
        Ok(Deck {
            s,
            bench,
            common,
            closing,
            opening,
            disks,
            y0,
            dt,
            every,
            k_dump: dump_every(s),
            v_s,
            v,
            min_settle_steps,
            max_settle_checks,
            max_steps: (s.run.max_time / dt).ceil() as u64,
            y_lo,
            x_lo,
            x_hi,
        })
    }

    /// The data file: our placement, ids from 1 (LAMMPS's) = our id + 1.
    fn data_file(&self) -> String {
        let (s, disks) = (self.s, &self.disks);
        let half_w = 0.5 * s.frame.width;
        let mut data = String::new();
        let _ = writeln!(
            data,
            "beltsim-rapier placement: N = {}, seed {} (placement::place), d = m = g = 1\n",
            disks.len(),
            s.seed
        );
        let _ = writeln!(data, "{} atoms\n1 atom types\n", disks.len());
        let _ = writeln!(data, "{} {} xlo xhi", g(-half_w - 1.0), g(half_w + 1.0));
        let _ = writeln!(
            data,
            "{} {} ylo yhi",
            g(self.y_lo),
            g(s.frame_height() + 1.0)
        );
        let _ = writeln!(data, "-0.5 0.5 zlo zhi\n\nAtoms # sphere\n");
        for d in disks {
            // id, type, diameter, density, x, y, z. `atom_style sphere` takes the mass as density
            // times the volume of a sphere, 4/3 pi r^3, even in 2-D: the density written is the
            // one that gives the disk its mass m_i (ours, proportional to its area).
            let (mass, _) = crate::engine::Bodies::mass_properties(d.radius);
            let density = mass / (4.0 / 3.0 * std::f64::consts::PI * d.radius.powi(3));
            let _ = writeln!(
                data,
                "{} 1 {} {} {} {} 0",
                d.id + 1,
                g(2.0 * d.radius),
                g(density),
                g(d.pos.x),
                g(d.pos.y)
            );
        }
        if self.bench.is_some() {
            let _ = writeln!(data, "\nVelocities\n");
            for d in disks {
                let _ = writeln!(
                    data,
                    "{} {} {} 0 0 0 {}",
                    d.id + 1,
                    g(d.vel.x),
                    g(d.vel.y),
                    g(d.omega)
                );
            }
        }
        data
    }

    /// The header comment: every parameter, and what is and is not equivalent to our engines.
    fn header_comment(&self) -> String {
        let (s, c) = (self.s, &self.s.contact);
        format!(
            "\
# beltsim-rapier LAMMPS deck: disks dragged by a conveyor belt against a barrier with an aperture.
# Made by `beltsim-rapier export lammps` from {scenario_file} (the scenario, in full, beside this file).
# Reduced units (units lj): d = m = g = 1; time in sqrt(d/g), velocity in sqrt(d g).
#
# N = {n}, A = {a} d, L = {l} d, H = {h:.4} d, mu (belt) = {mu}, v = {v} sqrt(d g), seed {seed}.
#
# Equivalent to docs/model.md (and to our engines):
#   contacts  gran/hooke/history: F_n = k_n xi - m_eff gamma_n v_n; LAMMPS's damping coefficients
#             are per unit effective mass, ours per contact, so gamma^LAMMPS = gamma / m_eff:
#             disk-disk (m_eff = m/2): gamma_n = {gn_dd}, gamma_t = {gt_dd};
#             disk-wall (m_eff = m, the wall an infinite-mass body): gamma_n = {gn_dw}, gamma_t = {gt_dw};
#             k_n = {kn}, k_t = {kt}, mu_p = {xmu}, dampflag 1 (tangential damping on);
#             Coulomb cap with the shear history rescaled (our contact.tangential = rescale).
#             Normal damping linear (paper): LAMMPS does not clip the attractive damping force
#             unless limit_damping is given, and our default (contact.damping = linear) does not
#             clip either.
#   disks     {disks}, fix nve/sphere disc: I = m r^2/2 = m d^2/8.
{damping_note}#   walls     fix wall/gran/region, one per wall, zero-thickness blocks (segments) and z cylinders
#             (circles): the nearest point of a region seen from outside, as ours.
#   time      dt = {dt}, velocity Verlet; damping at the half-step velocity (our reference engine).
#   protocol  our placement; settle at v_s = {v_s} for at least {min_settle_steps} steps (a free disk's
#             time to cross the frame, v_s/(mu g) + H/v_s, rounded up to a whole check), then until
#             the kinetic energy per disk (with rotation) < {ke_thr:e}, checked every {every} steps;
#             open; t = 0; remove disks {exit_d} d below the barrier every {every} steps; stop when
#             fewer than {min_pile} disks are above the barrier{max_exits_note}, or at t = {max_time}.
# Not equivalent:
#   belt      LAMMPS cannot integrate our per-disk 2-D belt shear spring, so this deck applies the
#             spring-free capped dashpot F = -u min(gamma_s, mu m g/|u|), u = v - v_belt: our
#             belt.shear_spring = false, which this scenario sets. A disk held against the belt
#             creeps at u = F/gamma_s instead of sticking (the model's law, shear_spring = true).
#   history   our engines start the discharge with fresh contact shear histories; LAMMPS keeps
#             the disk-disk histories across the opening (the wall fixes are new, so theirs restart).
#   stops     checked every {every} steps here, every step in ours; the importer cuts the crossings
#             at the same limits, so the measurement is the same.
#   walls     same discrete contact as ours: a head-on disk-wall restitution of 0.1823 at dt = 1e-4
#             (analytic 0.184), or 0.1769 when the contact starts exactly on a step boundary (one
#             step of damping at zero overlap; ours give 0.1768 then too). See
#             validation/lammps/REPORT.md.
#   overlap   no run.max_overlap check (LAMMPS has none); watch the log for lost atoms instead.
#   crossings from the band dump (every {k_dump} steps, within {band} d of the outlets' line),
#             interpolated between the two frames around the plane: see `beltsim-rapier import lammps`.
#
# Run:  lmp -in {input}     or    mpirun -np P lmp -in {input}
# Then: beltsim-rapier import lammps . --out results

",
            scenario_file = SCENARIO,
            disks = if s.disks.size.is_mono() {
                "diameter 1, mass 1 (set ... mass)".to_string()
            } else {
                format!(
                    "diameters {:?} (data file; ids in order of placement, largest first), mass m (d_i/d)^2 \
                     through the density column (LAMMPS takes density x 4/3 pi r^3); belt cap mu m_i g",
                    s.disks.size
                )
            },
            n = s.disks.count,
            a = g(s.barrier.aperture),
            l = g(s.frame.width),
            h = s.frame_height(),
            mu = g(s.belt.friction),
            v = g(self.v),
            seed = s.seed,
            damping_note = match c.damping_mass {
                DampingMass::PerUnitMass => "#   damping   contact.damping_mass = per_unit_mass: our gamma_n, gamma_t are LAMMPS's coefficients as\n#             they are (per unit effective mass), so the lines above are ours unchanged.\n",
                _ => "#   damping   contact.damping_mass = effective (LAMMPS's convention): between disks of masses m_i, m_j\n#             the damping is gamma^LAMMPS m_i m_j/(m_i + m_j), ours gamma (m_eff / (m/2)): the same.\n",
            },
            gn_dd = g(lammps_damping(c, c.gamma_n, false)),
            gt_dd = g(lammps_damping(c, c.gamma_t, false)),
            gn_dw = g(lammps_damping(c, c.gamma_n, true)),
            gt_dw = g(lammps_damping(c, c.gamma_t, true)),
            kn = g(c.kn),
            kt = g(c.kt),
            xmu = g(c.friction),
            dt = g(self.dt),
            v_s = g(self.v_s),
            min_settle_steps = self.min_settle_steps,
            ke_thr = s.settle.kinetic_energy,
            every = self.every,
            exit_d = g(s.run.removal_distance),
            min_pile = s.measure.min_pile,
            max_exits_note = s.run.max_crossings.map(|m| format!(", after {m} crossings")).unwrap_or_default(),
            max_time = g(s.run.max_time),
            k_dump = self.k_dump,
            band = g(BAND),
            input = INPUT,
        )
    }

    /// Units, atoms, the pair style, the integrator, the belt and the computes the protocol reads.
    fn setup_commands(&self) -> String {
        let (s, c) = (self.s, &self.s.contact);
        format!(
            "\
units           lj
dimension       2
atom_style      sphere
boundary        f f p
newton          off
comm_modify     vel yes
read_data       {data}
{set_mass}neighbor        {skin} bin
neigh_modify    delay 0 every 1 check yes
timestep        {dt}

pair_style      gran/hooke/history {kn} {kt} {gn_dd} {gt_dd} {xmu} 1
pair_coeff      * *

fix             integrate all nve/sphere disc

# Belt: capped dashpot on u = v - v_belt, v_belt = (0, -vb): F = -u min(gamma_s, mu m g/|u|).
# Two dynamic groups, renewed every step from the half-step velocities the forces see: the
# disks sliding, |u|^2 > (mu m g/gamma_s)^2, get the capped force -mu m g u/|u| (addforce), the
# disks held get the dashpot -gamma_s u (fix viscous's -gamma_s v and a constant addforce
# gamma_s v_belt). Each formula names velocities only: an atom-style variable named inside
# another is evaluated again over every atom wherever it is named.
variable        vb equal {v_s}
variable        slides atom {u2}>{cap2}
group           sliding dynamic all var slides every 1
variable        holds atom {u2}<={cap2}
group           held dynamic all var holds every 1
variable        bfx atom -vx*{cap}/sqrt({u2})
variable        bfy atom -(vy+v_vb)*{cap}/sqrt({u2})
fix             belt sliding addforce v_bfx v_bfy 0.0
fix             belt_held held viscous {gt}
variable        bhy equal -{gt}*v_vb
fix             belt_held_v held addforce 0.0 v_bhy 0.0

# Kinetic energy per disk with rotation (I = m r^2/2), and the pile above the barrier.
compute         rw all property/atom radius omegaz
variable        keat atom 0.5*mass*(vx*vx+vy*vy)+0.25*mass*c_rw[1]*c_rw[1]*c_rw[2]*c_rw[2]
compute         ke all reduce sum v_keat
variable        kedisk equal c_ke/count(all)
region          above block INF INF {y0} INF INF INF units box
variable        pile equal count(all,above)
variable        exits equal {n}-v_pile
variable        t equal step*dt

",
            n = s.disks.count,
            data = DATA,
            // Equal disks: the mass m exactly (the density above gives it to rounding).
            set_mass = if s.disks.size.is_mono() {
                "set             type 1 mass 1.0\n"
            } else {
                ""
            },
            skin = g(s.neighbor.skin),
            dt = g(self.dt),
            kn = g(c.kn),
            kt = g(c.kt),
            gn_dd = g(lammps_damping(c, c.gamma_n, false)),
            gt_dd = g(lammps_damping(c, c.gamma_t, false)),
            xmu = g(c.friction),
            v_s = g(self.v_s),
            gt = g(c.gamma_t),
            cap = self.belt_cap(),
            cap2 = self.belt_cap_squared(),
            u2 = "(vx*vx+(vy+v_vb)*(vy+v_vb))",
            y0 = g(self.y0),
        )
    }

    /// The belt's cap mu m g in the atom-style variable: a number for equal disks, mu times
    /// each disk's mass (g = 1) otherwise.
    fn belt_cap(&self) -> String {
        let s = self.s;
        if s.disks.size.is_mono() {
            g(s.belt.friction * units::MASS * units::GRAVITY)
        } else {
            format!("({}*mass*{})", g(s.belt.friction), g(units::GRAVITY))
        }
    }

    /// The square of the slip speed at which the belt's dashpot reaches its cap,
    /// (mu m g / gamma_s)^2: a number for equal disks, that number per unit mass squared times
    /// each disk's mass squared otherwise.
    fn belt_cap_squared(&self) -> String {
        let s = self.s;
        let per_mass = s.belt.friction * units::GRAVITY / s.contact.gamma_t;
        if s.disks.size.is_mono() {
            g((per_mass * units::MASS).powi(2))
        } else {
            format!("(mass*mass*{})", g(per_mass * per_mass))
        }
    }

    /// One wall: its region and its `wall/gran/region` fix.
    fn wall_fix(&self, o: &mut String, id: &str, r: &RegionWall) {
        let c = &self.s.contact;
        let _ = writeln!(o, "# {}: {}", id, r.label);
        let _ = writeln!(o, "region          {id} {}", r.spec);
        let _ = writeln!(
            o,
            "fix             {id} all wall/gran/region hooke/history {} {} {} {} {} 1 region {id}",
            g(c.kn),
            g(c.kt),
            g(lammps_damping(c, c.gamma_n, true)),
            g(lammps_damping(c, c.gamma_t, true)),
            g(c.friction)
        );
    }

    /// Settling with the aperture closed, until the protocol's settled criterion holds.
    fn settle_section(&self) -> String {
        let s = self.s;
        format!(
            "
fix             2d all enforce2d

thermo          {every}
thermo_style    custom step v_t atoms v_pile v_kedisk ke
thermo_modify   norm no

# Settling with the aperture closed (thermo on the last step of each run keeps c_ke current).
print           \"beltsim: settling, at least {min_settle_steps} steps\"
run             {min_settle_steps}
variable        check loop {max_settle_checks}
label           settle
if              \"${{kedisk}} < {ke_thr:e}\" then \"jump SELF settled\"
run             {every} pre no post no
next            check
jump            SELF settle
print           \"beltsim: NOT SETTLED within settle.max_time = {settle_max} sqrt(d/g): KE per disk ${{kedisk}}\"
quit            1
label           settled
print           \"beltsim: settled t = $(step*dt:%.10g) steps $(step) ke_per_disk ${{kedisk}}\"

# Open the aperture: t = 0 of the discharge.
",
            every = self.every,
            min_settle_steps = self.min_settle_steps,
            max_settle_checks = self.max_settle_checks.max(1),
            ke_thr = s.settle.kinetic_energy,
            settle_max = g(s.settle.max_time),
        )
    }

    /// Opening: the closing walls go, the barrier's halves come, the clock restarts.
    fn open_section(&self, o: &mut String) {
        let s = self.s;
        let every = self.every;
        let _ = writeln!(
            o,
            "write_dump      all custom {SETTLED} id x y vx vy diameter modify format float %.17g"
        );
        for k in 0..self.closing.len() {
            let _ = writeln!(
                o,
                "unfix           close{k}\nregion          close{k} delete"
            );
        }
        for (k, r) in self.opening.iter().enumerate() {
            self.wall_fix(o, &format!("open{k}"), r);
        }
        let _ = write!(
            o,
            "\
unfix           2d
fix             2d all enforce2d
variable        vb equal {v}
reset_timestep  0
region          gone block INF INF INF {y_rm} INF INF units box
fix             remove all evaporate {every} {n} gone {seed_evap}
fix             stop_pile all halt {every} v_pile < {min_pile} error continue
",
            v = g(self.v),
            y_rm = g(self.y0 - s.run.removal_distance),
            n = s.disks.count,
            seed_evap = 1 + s.seed % 900_000_000,
            min_pile = s.measure.min_pile,
        );
        if let Some(m) = s.run.max_crossings {
            let _ = writeln!(
                o,
                "fix             stop_exits all halt {every} v_exits >= {m} error continue"
            );
        }
    }

    /// The discharge: the band dump around the barrier plane and the run itself.
    fn discharge_section(&self) -> String {
        let k_dump = self.k_dump;
        format!(
            "\
dump            cross all custom {k_dump} {DUMP} id x y vx vy diameter
dump_modify     cross thresh y > {yb_lo} thresh y < {yb_hi} thresh x > {xb_lo} thresh x < {xb_hi} format float %.10g
print           \"beltsim: open t = 0 belt {v} dump_every {k_dump}\"
run             {max_steps}
print           \"beltsim: done t = $(step*dt:%.10g) steps $(step) pile ${{pile}} exits ${{exits}}\"
",
            yb_lo = g(self.y0 - BAND),
            yb_hi = g(self.y0 + BAND),
            xb_lo = g(self.x_lo - 0.5 * self.s.disks.size.bounds().1),
            xb_hi = g(self.x_hi + 0.5 * self.s.disks.size.bounds().1),
            v = g(self.v),
            max_steps = self.max_steps,
        )
    }

    /// The timing deck's end: the settled pack stepped with the aperture open.
    fn bench_section(&self, steps: u64) -> String {
        format!(
            "
fix             2d all enforce2d
thermo          {every}
thermo_style    custom step atoms ke
# Timing only: the settled pack, aperture open, belt at v.
run             {steps}
",
            every = self.every,
        )
    }
}

fn write_deck(s: &Scenario, dir: &Path, bench: Option<Bench>) -> Result<Export, LammpsError> {
    let deck = Deck::new(s, bench)?;
    std::fs::create_dir_all(dir).map_err(|e| LammpsError::Io {
        path: dir.to_path_buf(),
        reason: e.to_string(),
    })?;
    let data = deck.data_file();
    let mut o = deck.header_comment();
    o.push_str(&deck.setup_commands());
    let _ = writeln!(o, "# Walls throughout");
    for (k, r) in deck.common.iter().enumerate() {
        deck.wall_fix(&mut o, &format!("wall{k}"), r);
    }
    let _ = writeln!(o, "# Walls that close the aperture while settling");
    for (k, r) in deck.closing.iter().enumerate() {
        deck.wall_fix(&mut o, &format!("close{k}"), r);
    }
    if let Some(b) = &deck.bench {
        o.push_str(&deck.bench_section(b.steps));
        return finish(s, dir, &data, &o, deck.common.len(), 0);
    }
    o.push_str(&deck.settle_section());
    deck.open_section(&mut o);
    o.push_str(&deck.discharge_section());
    let walls = deck.common.len() + deck.closing.len() + deck.opening.len();
    finish(s, dir, &data, &o, walls, deck.k_dump)
}

/// Writes the data file, the scenario and the input script (last) into `dir`.
fn finish(
    s: &Scenario,
    dir: &Path,
    data: &str,
    input: &str,
    walls: usize,
    dump_every: u64,
) -> Result<Export, LammpsError> {
    let write = |name: &str, text: &str| -> Result<PathBuf, LammpsError> {
        let p = dir.join(name);
        crate::files::write_atomic(&p, text.as_bytes()).map_err(|e| LammpsError::Io {
            path: p.clone(),
            reason: e.to_string(),
        })?;
        Ok(p)
    };
    write(DATA, data)?;
    write(
        SCENARIO,
        &serde_json::to_string_pretty(s).expect("a scenario serializes"),
    )?;
    let input = write(INPUT, input)?;
    Ok(Export {
        dir: dir.to_path_buf(),
        input,
        walls,
        dump_every,
    })
}

/// Writes into `dir` a two-disk deck (`INPUT`, `DATA`): disks of radii `radii` [d] and masses
/// proportional to their areas approach head-on at 1 sqrt(d g) each from `gap` [d] apart under
/// `law` (gran/hooke/history, the pair line of [`export`]) at time step `dt`, and the log's line
/// `HEAD_ON vx1 vx2` gives their velocities once the contact is over. It is the check that
/// LAMMPS integrates an unequal contact as our engines do (`validation::lammps::head_on_disks`).
pub fn export_head_on(
    law: &crate::physics::ContactLaw,
    radii: [f64; 2],
    gap: f64,
    dt: f64,
    dir: &Path,
) -> Result<(), LammpsError> {
    if law.damping_mass == DampingMass::Constant && radii != [units::RADIUS; 2] {
        return Err(LammpsError::Unsupported {
            what: "contact.damping_mass = \"constant\" between disks other than two of diameter d \
                   (gran/hooke/history multiplies the damping by the pair's effective mass)"
                .into(),
        });
    }
    let m = radii.map(|r| units::mass_of(2.0 * r));
    let x = [-(radii[0] + 0.5 * gap), radii[1] + 0.5 * gap];
    let half_box = 4.0 * (radii[0] + radii[1] + gap);
    let data = format!(
        "head-on collision of two disks\n\n2 atoms\n1 atom types\n\n\
         {lo} {hi} xlo xhi\n{lo} {hi} ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n\
         1 1 {d0} 1 {x0} 0 0\n2 1 {d1} 1 {x1} 0 0\n\nVelocities\n\n1 1 0 0 0 0 0\n2 -1 0 0 0 0 0\n",
        lo = g(-half_box),
        hi = g(half_box),
        d0 = g(2.0 * radii[0]),
        d1 = g(2.0 * radii[1]),
        x0 = g(x[0]),
        x1 = g(x[1]),
    );
    // The contact is over by gap/2 + a few contact times; 0.1 sqrt(d/g) is ample for the paper's law.
    let steps = (0.1 / dt).ceil() as u64;
    let input = format!(
        "\
units           lj
dimension       2
atom_style      sphere
atom_modify     map array
boundary        f f p
newton          off
comm_modify     vel yes
read_data       {data}
set             atom 1 mass {m0}
set             atom 2 mass {m1}
neighbor        0.1 bin
neigh_modify    delay 0 every 1 check yes
timestep        {dt}
pair_style      gran/hooke/history {kn} {kt} {gn} {gt} {xmu} 1
pair_coeff      * *
fix             integrate all nve/sphere disc
fix             2d all enforce2d
run             {steps}
variable        v1 equal vx[1]
variable        v2 equal vx[2]
print           \"HEAD_ON ${{v1}} ${{v2}}\"
",
        data = DATA,
        m0 = g(m[0]),
        m1 = g(m[1]),
        dt = g(dt),
        kn = g(law.kn),
        kt = g(law.kt),
        gn = g(lammps_damping(law, law.gamma_n, false)),
        gt = g(lammps_damping(law, law.gamma_t, false)),
        xmu = g(law.friction),
    );
    for (name, text) in [(DATA, data), (INPUT, input)] {
        let p = dir.join(name);
        crate::files::write_atomic(&p, text.as_bytes()).map_err(|e| LammpsError::Io {
            path: p.clone(),
            reason: e.to_string(),
        })?;
    }
    Ok(())
}
