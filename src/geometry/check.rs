//! Refuses geometries that cannot run: a primitive that is degenerate or crosses itself, a
//! non-convex polygon, an obstacle that overlaps a wall, an outlet narrower than the smallest disk, and a
//! geometry with no way out. Each error names the config key and the primitive.

use super::builders::parts::arc_sweep;
use super::builders::Plan;
use super::config::{Barrier, BarrierKind, Edge, Primitive};
use super::error::err;
pub use super::error::GeometryError;
use super::{cross, Segment, Wall};
use crate::files::number;
use crate::physics::{units, Vec2};

/// The farthest a geometry point may lie from the origin [d] (the widest frame is 1e6 d).
const MAX_COORDINATE: f64 = 1e7;

/// True if the closed segments pq and rs share a point.
pub fn segments_intersect(p: Vec2, q: Vec2, r: Vec2, s: Vec2) -> bool {
    let d1 = cross(q - p, r - p);
    let d2 = cross(q - p, s - p);
    let d3 = cross(s - r, p - r);
    let d4 = cross(s - r, q - r);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |a: Vec2, b: Vec2, c: Vec2| {
        Segment { a, b }.closest_point(c).metric_distance(&c) <= 1e-12 * (1.0 + c.norm())
    };
    on(p, q, r) || on(p, q, s) || on(r, s, p) || on(r, s, q)
}

fn fmt_pt(p: Vec2) -> String {
    format!("({:.3}, {:.3})", p.x, p.y)
}

/// A polyline: at least two points, no two neighbours equal, no two segments crossing.
fn check_polyline(key: &str, label: &str, pts: &[Vec2]) -> Result<(), GeometryError> {
    if pts.len() < 2 {
        return err(
            key,
            format!("{label} needs at least 2 points, has {}", pts.len()),
        );
    }
    for k in 0..pts.len() - 1 {
        if pts[k] == pts[k + 1] {
            return err(key, format!("{label}: points {k} and {} coincide", k + 1));
        }
    }
    let n = pts.len() - 1;
    for i in 0..n {
        for j in i + 1..n {
            let (a, b, c, d) = (pts[i], pts[i + 1], pts[j], pts[j + 1]);
            let hit = if j == i + 1 {
                // Neighbours share a point; they cross only if one folds back on the other.
                cross(b - a, d - c) == 0.0 && (b - a).dot(&(d - c)) < 0.0
            } else {
                segments_intersect(a, b, c, d)
            };
            if hit {
                return err(
                    key,
                    format!(
                        "{label} crosses itself: segment {i} {}-{} meets segment {j} {}-{}",
                        fmt_pt(a),
                        fmt_pt(b),
                        fmt_pt(c),
                        fmt_pt(d)
                    ),
                );
            }
        }
    }
    Ok(())
}

/// A polygon: at least three points, convex, winding round once.
fn check_polygon(key: &str, label: &str, pts: &[Vec2]) -> Result<(), GeometryError> {
    let n = pts.len();
    if n < 3 {
        return err(key, format!("{label} needs at least 3 points, has {n}"));
    }
    // Convex: every turn has the same sense, and the edges go round once.
    let mut sign = 0.0;
    let mut turning = 0.0;
    for k in 0..n {
        let (a, b, c) = (pts[k], pts[(k + 1) % n], pts[(k + 2) % n]);
        let (u, w) = (b - a, c - b);
        if u.norm() == 0.0 {
            return err(
                key,
                format!("{label}: points {k} and {} coincide", (k + 1) % n),
            );
        }
        let t = cross(u, w);
        if t == 0.0 {
            continue;
        }
        if sign == 0.0 {
            sign = t.signum();
        } else if t.signum() != sign {
            return err(
                key,
                format!(
                    "{label} is not convex: it turns the other way at point {}  {}",
                    (k + 1) % n,
                    fmt_pt(b)
                ),
            );
        }
        turning += t.atan2(u.dot(&w));
    }
    if sign == 0.0 || (turning.abs() - std::f64::consts::TAU).abs() > 1e-6 {
        return err(
            key,
            format!("{label} is not convex (it has no area, or winds round more than once)"),
        );
    }
    Ok(())
}

/// The checks of one primitive on its own.
fn check_primitive(key: &str, p: &Primitive) -> Result<(), GeometryError> {
    let label = p.label();
    let finite = |x: &[f64]| x.iter().all(|v| v.is_finite());
    let pts: Vec<Vec2> = match p {
        Primitive::Segment { from, to, .. } => {
            vec![Vec2::new(from[0], from[1]), Vec2::new(to[0], to[1])]
        }
        Primitive::Polyline { points, .. } | Primitive::Polygon { points, .. } => {
            points.iter().map(|q| Vec2::new(q[0], q[1])).collect()
        }
        Primitive::Arc { center, .. } | Primitive::Circle { center, .. } => {
            vec![Vec2::new(center[0], center[1])]
        }
    };
    if !pts.iter().all(|q| finite(&[q.x, q.y])) {
        return err(key, format!("{label}: a coordinate is not a finite number"));
    }
    if let Some(q) = pts
        .iter()
        .find(|q| q.x.abs().max(q.y.abs()) > MAX_COORDINATE)
    {
        return err(
            key,
            format!(
                "{label}: the point ({}, {}) lies beyond {} d of the frame's centre",
                number(q.x),
                number(q.y),
                number(MAX_COORDINATE)
            ),
        );
    }
    match p {
        Primitive::Segment { .. } => {
            if (pts[1] - pts[0]).norm() == 0.0 {
                return err(key, format!("{label} has zero length"));
            }
        }
        Primitive::Polyline { .. } => check_polyline(key, &label, &pts)?,
        Primitive::Arc {
            radius, start, end, ..
        } => {
            if !(finite(&[*radius, *start, *end]) && *radius > 0.0) {
                return err(
                    key,
                    format!(
                        "{label}: radius = {} must be a positive number (and start, end finite)",
                        number(*radius)
                    ),
                );
            }
            if arc_sweep(*start, *end) == 0.0 {
                return err(
                    key,
                    format!(
                        "{label}: start = end = {} degrees, an arc of no length",
                        number(*start)
                    ),
                );
            }
        }
        Primitive::Circle { radius, .. } => {
            if !(radius.is_finite() && *radius > 0.0) {
                return err(
                    key,
                    format!(
                        "{label}: radius = {} must be a positive number",
                        number(*radius)
                    ),
                );
            }
        }
        Primitive::Polygon { .. } => check_polygon(key, &label, &pts)?,
    }
    Ok(())
}

/// Keys that only one builder reads, refused for the others rather than silently ignored.
fn check_builder_keys(b: &Barrier) -> Result<(), GeometryError> {
    if b.thickness != 0.0 && b.kind != BarrierKind::Flat {
        return err(
            "barrier.thickness",
            format!(
                "= {}: only barrier.kind = flat has a thickness (this one is {})",
                number(b.thickness),
                b.kind.name()
            ),
        );
    }
    if b.edge != Edge::Square && b.thickness == 0.0 {
        return err(
            "barrier.edge",
            "= round: a barrier of thickness 0 (a line) has no edge shape; set barrier.thickness",
        );
    }
    Ok(())
}

/// Everything checkable before the geometry is built.
pub fn check_barrier(b: &Barrier, width: f64) -> Result<(), GeometryError> {
    check_builder_keys(b)?;
    super::builders::builder(b.kind).check(b, width)?;
    for (i, p) in b.extra.iter().enumerate() {
        check_primitive(&format!("barrier.extra[{i}]"), p)?;
    }
    if let Some(outlets) = &b.outlets {
        for (k, e) in outlets.iter().enumerate() {
            let key = format!("barrier.outlets[{k}]");
            if !e.from.iter().chain(&e.to).all(|x| x.is_finite()) {
                return err(
                    key,
                    format!("outlet \"{}\": a coordinate is not a finite number", e.name),
                );
            }
            if let Some(x) = e
                .from
                .iter()
                .chain(&e.to)
                .find(|x| x.abs() > MAX_COORDINATE)
            {
                return err(
                    key,
                    format!(
                        "outlet \"{}\": the coordinate {} lies beyond {} d of the frame's centre",
                        e.name,
                        number(*x),
                        number(MAX_COORDINATE)
                    ),
                );
            }
            if outlets[..k].iter().any(|o| o.name == e.name) {
                return err(key, format!("outlet name \"{}\" is used twice", e.name));
            }
        }
    }
    Ok(())
}

/// True if two walls share a point, or one solid wall holds a point of the other.
fn walls_overlap(a: &Wall, b: &Wall) -> bool {
    let (pa, pb) = (a.outline(1e-4), b.outline(1e-4));
    if pa.iter().any(|p| b.contains(*p)) || pb.iter().any(|p| a.contains(*p)) {
        return true;
    }
    pa.windows(2).any(|s| {
        pb.windows(2)
            .any(|t| segments_intersect(s[0], s[1], t[0], t[1]))
    })
}

/// The checks of the built geometry: obstacles clear of the walls, outlets at least as wide as
/// the smallest disk (`d_min` [d], of `disks.size`) and reachable from the pile by it.
pub fn check_plan(plan: &Plan, d_min: f64) -> Result<(), GeometryError> {
    let g = &plan.geometry;
    let name = |k: usize| &plan.origins[k].label;
    for (i, w) in g.open.iter().enumerate() {
        // The builders' own walls may meet (a disk-built barrier's disks touch, a round edge
        // meets its block's faces); only obstacles a user adds must stand clear.
        let added = ["barrier.extra", "barrier.obstacle"]
            .iter()
            .any(|k| plan.origins[i].key.starts_with(k));
        if !added || !matches!(w, Wall::Circle(_) | Wall::Polygon(_)) {
            continue;
        }
        for (j, o) in g.open.iter().enumerate() {
            if j != i && walls_overlap(w, o) {
                return err(
                    &plan.origins[i].key,
                    format!("{} overlaps {} ({})", name(i), name(j), plan.origins[j].key),
                );
            }
        }
    }
    outside_the_frame(plan)?;
    outlets_within_the_frame(plan)?;
    if g.outlets.is_empty() {
        return err("barrier.outlets", "no way out: the geometry has no outlet");
    }
    for (k, e) in g.outlets.iter().enumerate() {
        let width = e.span.length();
        if width < d_min {
            return err(
                &plan.outlet_keys[k],
                format!(
                    "outlet \"{}\" is {width:.3} d wide, narrower than the smallest disk ({d_min} d)",
                    e.name
                ),
            );
        }
    }
    reachable(plan, d_min)
}

/// A free-form primitive that no disk can ever touch (wholly beside, above or below the frame)
/// is a typo in a coordinate, not a design: refused.
fn outside_the_frame(plan: &Plan) -> Result<(), GeometryError> {
    let g = &plan.geometry;
    let mut lo = Vec2::new(f64::INFINITY, f64::INFINITY);
    let mut hi = -lo;
    for (w, o) in g.open.iter().zip(&plan.origins) {
        if o.key.starts_with("frame.") {
            for p in w.outline(1e-2) {
                lo = lo.inf(&p);
                hi = hi.sup(&p);
            }
        }
    }
    for e in &g.outlets {
        for p in [e.span.a, e.span.b] {
            lo.y = lo.y.min(p.y - g.removal_distance);
        }
    }
    let r = 0.5 * units::DIAMETER;
    for (w, o) in g.open.iter().zip(&plan.origins) {
        if !o.key.starts_with("barrier.extra") {
            continue;
        }
        let pts = w.outline(1e-2);
        let beside = pts.iter().all(|p| p.x < lo.x - r)
            || pts.iter().all(|p| p.x > hi.x + r)
            || pts.iter().all(|p| p.y < lo.y - r)
            || pts.iter().all(|p| p.y > hi.y + r);
        if beside {
            return err(
                &o.key,
                format!(
                    "{} lies outside the frame (x in [{:.2}, {:.2}] d, y in [{:.2}, {:.2}] d): no disk can reach it",
                    o.label, lo.x, hi.x, lo.y, hi.y
                ),
            );
        }
    }
    Ok(())
}

/// An outlet whose line reaches past a side wall (or above the back wall) counts crossings
/// where no disk can be, and its flow can no longer be told from the wall's: its ends must lie
/// within the frame.
fn outlets_within_the_frame(plan: &Plan) -> Result<(), GeometryError> {
    // Coordinates to the thousandth of a diameter, as the outlet's ends are shown.
    let short = |x: f64| {
        let s = format!("{x:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".to_string()
        } else {
            s.to_string()
        }
    };
    let g = &plan.geometry;
    let (l, h) = (g.placement.max.x, g.placement.max.y);
    let tolerance = 1e-9 * l.abs().max(1.0);
    for (k, e) in g.outlets.iter().enumerate() {
        for p in [e.span.a, e.span.b] {
            let past = if p.x < -l - tolerance {
                Some(format!("x = {} d, past the left side wall", short(p.x)))
            } else if p.x > l + tolerance {
                Some(format!("x = {} d, past the right side wall", short(p.x)))
            } else if p.y > h + tolerance {
                Some(format!("y = {} d, above the back wall", short(p.y)))
            } else {
                None
            };
            if let Some(past) = past {
                return err(
                    &plan.outlet_keys[k],
                    format!(
                        "outlet \"{}\" {}-{} reaches {past}: an outlet's ends lie within the frame, x in [{}, {}] d (frame.width = {} d) and y below its back wall at {} d",
                        e.name,
                        fmt_pt(e.span.a),
                        fmt_pt(e.span.b),
                        short(-l),
                        short(l),
                        short(2.0 * l),
                        short(h)
                    ),
                );
            }
        }
    }
    Ok(())
}

/// The grid of possible disk centres the flood fill runs on, around every wall and outlet.
struct FillGrid {
    x0: f64,
    y0: f64,
    nx: usize,
    ny: usize,
}

/// Grid spacing of the flood fill [d].
const FILL_SPACING: f64 = 0.1;

impl FillGrid {
    /// The grid from 2 d below and beside everything up to 2 d above the barrier's highest point
    /// (below the back wall); None when it would be too large to check cheaply.
    fn around(plan: &Plan) -> Option<Self> {
        let g = &plan.geometry;
        let mut lo = g.placement.min;
        let mut hi = g.placement.max;
        let mut top = g.placement.min.y;
        let mut bottom = g.placement.min.y;
        for (k, w) in g.open.iter().enumerate() {
            for p in w.outline(1e-2) {
                lo = lo.inf(&p);
                hi = hi.sup(&p);
                bottom = bottom.min(p.y);
                if !plan.origins[k].key.starts_with("frame.") {
                    top = top.max(p.y);
                }
            }
        }
        for e in &g.outlets {
            for p in [e.span.a, e.span.b] {
                lo = lo.inf(&p);
                hi = hi.sup(&p);
                top = top.max(p.y);
                bottom = bottom.min(p.y);
            }
        }
        let y_top = (top + 2.0).min(g.placement.max.y - units::DIAMETER);
        let (x0, y0) = (lo.x - 2.0, bottom - 2.0);
        // Counted in floating point first: a far coordinate would saturate the integers, and
        // their product wrap round.
        let nx = ((hi.x + 2.0 - x0) / FILL_SPACING).ceil().max(0.0) + 1.0;
        let ny = ((y_top - y0) / FILL_SPACING).ceil().max(1.0) + 1.0;
        (nx * ny <= 4e6).then_some(FillGrid {
            x0,
            y0,
            nx: nx as usize,
            ny: ny as usize,
        })
    }

    fn at(&self, c: usize) -> Vec2 {
        let (ix, iy) = (c % self.nx, c / self.nx);
        Vec2::new(
            self.x0 + ix as f64 * FILL_SPACING,
            self.y0 + iy as f64 * FILL_SPACING,
        )
    }

    /// The cells the centre of a disk of `radius` [d] reaches from the top row inside the frame
    /// without touching a wall (a disk beyond an outlet has left: the fill does not come back in
    /// through another).
    fn fill_from_pile(&self, g: &super::Geometry, radius: f64) -> Vec<bool> {
        let (nx, ny) = (self.nx, self.ny);
        let clear = radius - 0.05;
        let free: Vec<bool> = (0..nx * ny)
            .map(|c| {
                let p = self.at(c);
                g.open
                    .iter()
                    .all(|w| !w.contains(p) && w.distance(p) >= clear)
            })
            .collect();
        let mut seen = vec![false; nx * ny];
        let mut stack: Vec<usize> = (0..nx)
            .map(|ix| (ny - 1) * nx + ix)
            .filter(|&c| {
                let p = self.at(c);
                free[c] && p.x > g.placement.min.x && p.x < g.placement.max.x
            })
            .collect();
        for &c in &stack {
            seen[c] = true;
        }
        while let Some(c) = stack.pop() {
            let (ix, iy) = (c % nx, c / nx);
            if g.outlets.iter().any(|e| e.side(self.at(c)) < 0.0) {
                continue;
            }
            let mut push = |n: usize| {
                if free[n] && !seen[n] {
                    seen[n] = true;
                    stack.push(n);
                }
            };
            if ix > 0 {
                push(c - 1);
            }
            if ix + 1 < nx {
                push(c + 1);
            }
            if iy > 0 {
                push(c - nx);
            }
            if iy + 1 < ny {
                push(c + nx);
            }
        }
        seen
    }
}

/// Flood-fills the places a disk centre can be (at least nearly a radius from every wall) from
/// the top of the barrier region, and asks that each outlet be reached.
fn reachable(plan: &Plan, d_min: f64) -> Result<(), GeometryError> {
    let g = &plan.geometry;
    let Some(grid) = FillGrid::around(plan) else {
        return Ok(()); // too large to check cheaply; the run will tell
    };
    let seen = grid.fill_from_pile(g, 0.5 * d_min);
    for (k, e) in g.outlets.iter().enumerate() {
        let out = (0..seen.len()).any(|c| {
            let p = grid.at(c);
            seen[c] && g.crossed_outlet(p) == Some(k) && e.span_distance(p) < 1.0
        });
        if !out {
            let mid = (e.span.a + e.span.b) * 0.5;
            let (j, _) = g
                .open
                .iter()
                .enumerate()
                .map(|(j, w)| (j, w.distance(mid)))
                .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
            return err(
                &plan.outlet_keys[k],
                format!(
                    "no way out through outlet \"{}\" {}-{}: no disk can reach it from the pile (nearest wall: {}, {})",
                    e.name,
                    fmt_pt(e.span.a),
                    fmt_pt(e.span.b),
                    plan.origins[j].label,
                    plan.origins[j].key
                ),
            );
        }
    }
    Ok(())
}
