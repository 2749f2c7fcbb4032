//! The builders of the barrier (`flat`, `funnel`, `slanted`, `double`, `obstacle`, `custom`) and
//! the free-form primitives of `barrier.extra`, turned into the walls and outlets of a
//! [`Geometry`]. Every wall keeps the config key and the name it came from, for error messages
//! and drawings.

use super::config::{Barrier, BarrierKind, Primitive};
use super::{barrier_edges, flat, Arc, Circle, Geometry, Outlet, Polygon, Rect, Segment, Wall};
use crate::physics::Vec2;

/// Where a wall came from: the config key that made it and a readable name.
#[derive(Clone, Debug, PartialEq)]
pub struct Origin {
    pub key: String,
    pub label: String,
}

/// A geometry with the origin of each of its open walls and outlets.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub geometry: Geometry,
    /// `origins[k]` made `geometry.open[k]`.
    pub origins: Vec<Origin>,
    /// `outlet_keys[k]` made `geometry.outlets[k]`.
    pub outlet_keys: Vec<String>,
}

fn v(p: [f64; 2]) -> Vec2 {
    Vec2::new(p[0], p[1])
}

fn seg(a: Vec2, b: Vec2) -> Wall {
    Wall::Segment(Segment { a, b })
}

pub(super) fn origin(key: &str, label: impl Into<String>) -> Origin {
    Origin {
        key: key.into(),
        label: label.into(),
    }
}

/// Height of the funnel walls' upper ends above the aperture [d].
fn funnel_height(width: f64, aperture: f64, half_angle_deg: f64) -> f64 {
    let t = half_angle_deg.to_radians();
    if half_angle_deg >= 90.0 {
        0.0
    } else {
        0.5 * (width - aperture) / t.tan()
    }
}

/// The walls a free-form primitive makes.
pub fn primitive_walls(p: &Primitive) -> Vec<Wall> {
    match p {
        Primitive::Segment { from, to, .. } => vec![seg(v(*from), v(*to))],
        Primitive::Polyline { points, .. } => {
            points.windows(2).map(|w| seg(v(w[0]), v(w[1]))).collect()
        }
        Primitive::Arc {
            center,
            radius,
            start,
            end,
            ..
        } => vec![Wall::Arc(Arc {
            center: v(*center),
            radius: *radius,
            start: start.to_radians(),
            sweep: arc_sweep(*start, *end).to_radians(),
        })],
        Primitive::Circle { center, radius, .. } => vec![Wall::Circle(Circle {
            center: v(*center),
            radius: *radius,
        })],
        Primitive::Polygon { points, .. } => {
            let mut pts: Vec<Vec2> = points.iter().map(|p| v(*p)).collect();
            if signed_area(&pts) < 0.0 {
                pts.reverse();
            }
            vec![Wall::Polygon(Polygon { points: pts })]
        }
    }
}

/// Counter-clockwise sweep from `start` to `end` [degrees], in [0, 360] (0 only if equal).
pub fn arc_sweep(start: f64, end: f64) -> f64 {
    let d = end - start;
    if d > 0.0 && d <= 360.0 {
        d
    } else {
        d.rem_euclid(360.0)
    }
}

/// The signed area of a polygon (positive counter-clockwise).
pub fn signed_area(p: &[Vec2]) -> f64 {
    let n = p.len();
    (0..n)
        .map(|k| super::cross(p[k], p[(k + 1) % n]))
        .sum::<f64>()
        * 0.5
}

/// The lowest y at which disks may be placed: above every barrier wall.
pub fn floor(b: &Barrier, width: f64) -> f64 {
    match b.kind {
        BarrierKind::Funnel => funnel_height(width, b.aperture, b.half_angle),
        BarrierKind::Slanted => 0.5 * width * b.angle.to_radians().tan().abs(),
        BarrierKind::Custom => b
            .extra
            .iter()
            .filter(|p| {
                matches!(
                    p,
                    Primitive::Segment { .. } | Primitive::Polyline { .. } | Primitive::Arc { .. }
                )
            })
            .flat_map(primitive_walls)
            .flat_map(|w| w.outline(1e-3))
            .map(|p| p.y)
            .fold(0.0, f64::max),
        _ => 0.0,
    }
}

/// The side walls (from their bottoms `left_bottom`, `right_bottom` up to `h`) and the back wall.
pub(super) fn frame_walls(
    l: f64,
    h: f64,
    left_bottom: f64,
    right_bottom: f64,
) -> Vec<(Wall, Origin)> {
    vec![
        (
            seg(Vec2::new(-l, left_bottom), Vec2::new(-l, h)),
            origin("frame.width", "left side wall"),
        ),
        (
            seg(Vec2::new(l, right_bottom), Vec2::new(l, h)),
            origin("frame.width", "right side wall"),
        ),
        (
            seg(Vec2::new(-l, h), Vec2::new(l, h)),
            origin("frame.height", "back wall"),
        ),
    ]
}

pub(super) fn outlet(name: &str, from: Vec2, to: Vec2, inward: Vec2) -> Outlet {
    Outlet {
        name: name.into(),
        span: Segment { a: from, b: to },
        inward,
    }
}

pub(super) const UP: Vec2 = Vec2::new(0.0, 1.0);

/// What a builder makes: the open walls with their origins, the closed walls when they are not
/// "open + a segment across each outlet", and the outlets.
pub(super) type Built = (Vec<(Wall, Origin)>, Option<Vec<Wall>>, Vec<Outlet>);

/// `flat` (the paper's barrier, [`flat::build`] unchanged) and `obstacle` (flat plus a circle).
fn build_flat(b: &Barrier, width: f64, height: f64, removal_distance: f64) -> Built {
    let g = flat::build(width, b.aperture, height, removal_distance);
    let names = [
        origin("frame.width", "left side wall"),
        origin("frame.width", "right side wall"),
        origin("frame.height", "back wall"),
        origin("barrier.aperture", "barrier left of the aperture"),
        origin("barrier.aperture", "barrier right of the aperture"),
    ];
    let mut open: Vec<(Wall, Origin)> = g.open.into_iter().zip(names).collect();
    let mut closed = g.closed;
    if b.kind == BarrierKind::Obstacle {
        let c = Wall::Circle(Circle {
            center: Vec2::new(0.0, b.obstacle_distance),
            radius: 0.5 * b.obstacle_diameter,
        });
        closed.push(c.clone());
        let label = format!(
            "obstacle (circle of diameter {} d, centre {} d above the aperture)",
            b.obstacle_diameter, b.obstacle_distance
        );
        open.push((c, origin("barrier.obstacle_diameter", label)));
    }
    (open, Some(closed), g.outlets)
}

/// `funnel`: two walls from the aperture's edges up to the side walls at height `hf`.
fn build_funnel(b: &Barrier, l: f64, h: f64, hf: f64) -> Built {
    let a = 0.5 * b.aperture;
    let mut open = frame_walls(l, h, hf, hf);
    open.push((
        seg(Vec2::new(-l, hf), Vec2::new(-a, 0.0)),
        origin("barrier.half_angle", "left funnel wall"),
    ));
    open.push((
        seg(Vec2::new(a, 0.0), Vec2::new(l, hf)),
        origin("barrier.half_angle", "right funnel wall"),
    ));
    let e = outlet("aperture", Vec2::new(-a, 0.0), Vec2::new(a, 0.0), UP);
    (open, None, vec![e])
}

/// `slanted`: the flat barrier turned by `angle` about the aperture's centre.
fn build_slanted(b: &Barrier, l: f64, h: f64) -> Built {
    let a = 0.5 * b.aperture;
    let t = b.angle.to_radians();
    let dir = Vec2::new(t.cos(), t.sin());
    let (yl, yr) = (-l * t.tan(), l * t.tan());
    let mut open = frame_walls(l, h, yl, yr);
    open.push((
        seg(Vec2::new(-l, yl), -dir * a),
        origin("barrier.angle", "slanted barrier left of the aperture"),
    ));
    open.push((
        seg(dir * a, Vec2::new(l, yr)),
        origin("barrier.angle", "slanted barrier right of the aperture"),
    ));
    let e = outlet("aperture", -dir * a, dir * a, Vec2::new(-t.sin(), t.cos()));
    (open, None, vec![e])
}

/// `double`: two apertures of width `aperture` with `gap` of barrier between them.
fn build_double(b: &Barrier, l: f64, h: f64) -> Built {
    let g = 0.5 * b.gap;
    let mut open = frame_walls(l, h, 0.0, 0.0);
    let p = |x: f64| Vec2::new(x, 0.0);
    open.push((
        seg(p(-l), p(-g - b.aperture)),
        origin("barrier.gap", "barrier left of the left aperture"),
    ));
    open.push((
        seg(p(-g), p(g)),
        origin("barrier.gap", "barrier between the apertures"),
    ));
    open.push((
        seg(p(g + b.aperture), p(l)),
        origin("barrier.gap", "barrier right of the right aperture"),
    ));
    let outlets = vec![
        outlet("left", p(-g - b.aperture), p(-g), UP),
        outlet("right", p(g), p(g + b.aperture), UP),
    ];
    (open, None, outlets)
}

/// `custom`: the frame only, its side walls down to the lowest point of the `extra` walls.
fn build_custom(b: &Barrier, l: f64, h: f64) -> Built {
    let bottom = b
        .extra
        .iter()
        .flat_map(primitive_walls)
        .flat_map(|w| w.outline(1e-3))
        .map(|p| p.y)
        .fold(0.0, f64::min);
    (frame_walls(l, h, bottom, bottom), None, Vec::new())
}

/// Adds the `extra` primitives to the open walls (and to the closed ones, when given).
fn add_extra(b: &Barrier, open: &mut Vec<(Wall, Origin)>, closed: &mut Option<Vec<Wall>>) {
    for (i, p) in b.extra.iter().enumerate() {
        let key = format!("barrier.extra[{i}]");
        let walls = primitive_walls(p);
        let many = walls.len() > 1;
        for (k, w) in walls.into_iter().enumerate() {
            let label = if many {
                format!("{} (segment {k})", p.label())
            } else {
                p.label()
            };
            if let Some(c) = closed.as_mut() {
                c.push(w.clone());
            }
            open.push((w, origin(&key, label)));
        }
    }
}

/// The outlets named in `barrier.outlets`, each with its normal pointing into the frame.
fn named_outlets(list: &[super::config::OutletSpec], placement: Rect) -> Vec<Outlet> {
    let centre = (placement.min + placement.max) * 0.5;
    list.iter()
        .map(|e| {
            let (from, to) = (v(e.from), v(e.to));
            let d = to - from;
            let mut n = Vec2::new(-d.y, d.x) / d.norm().max(f64::MIN_POSITIVE);
            if n.dot(&(centre - from)) < 0.0 {
                n = -n;
            }
            outlet(&e.name, from, to, n)
        })
        .collect()
}

/// Builds the geometry of a barrier section in a frame of inner width `width` whose back wall is
/// `height` above the barrier plane. The paper's flat barrier is [`flat::build`] unchanged.
pub fn plan(b: &Barrier, width: f64, height: f64, removal_distance: f64) -> Plan {
    let (l, h) = (0.5 * width, height);
    let y0 = floor(b, width);
    let placement = Rect {
        min: Vec2::new(-l, y0),
        max: Vec2::new(l, h),
    };
    let (mut open, mut closed, mut outlets) = match b.kind {
        BarrierKind::Flat if b.thickness > 0.0 => barrier_edges::thick(b, width, height),
        BarrierKind::Flat | BarrierKind::Obstacle => build_flat(b, width, height, removal_distance),
        BarrierKind::Disks => barrier_edges::disks(b, width, height),
        BarrierKind::Funnel => build_funnel(b, l, h, y0),
        BarrierKind::Slanted => build_slanted(b, l, h),
        BarrierKind::Double => build_double(b, l, h),
        BarrierKind::Custom => build_custom(b, l, h),
    };
    let key = match b.kind {
        BarrierKind::Flat | BarrierKind::Obstacle | BarrierKind::Disks => {
            "barrier.aperture".to_string()
        }
        BarrierKind::Double => "barrier.gap".to_string(),
        _ => format!("barrier.kind = {}", b.kind.name()),
    };
    let mut outlet_keys = vec![key; outlets.len()];
    add_extra(b, &mut open, &mut closed);
    if let Some(list) = &b.outlets {
        outlets = named_outlets(list, placement);
        outlet_keys = (0..list.len())
            .map(|k| format!("barrier.outlets[{k}]"))
            .collect();
        closed = None;
    }
    let (walls, origins): (Vec<Wall>, Vec<Origin>) = open.into_iter().unzip();
    let closed = closed.unwrap_or_else(|| {
        let mut c = walls.clone();
        c.extend(outlets.iter().map(|e: &Outlet| Wall::Segment(e.span)));
        c
    });
    Plan {
        geometry: Geometry {
            closed,
            open: walls,
            placement,
            outlets,
            removal_distance,
            belt_direction: Vec2::new(0.0, -1.0),
        },
        origins,
        outlet_keys,
    }
}
