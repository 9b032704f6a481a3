//! A scenario file's attribute values: numbers in a range, points, waypoints and polygons,
//! each refused with the file, line and column of the attribute and what to give instead.

use glam::Vec2;

use crate::asset::dom::{Attr, Document};
use crate::error::Result;
use crate::sim::scenario::Waypoint;

/// The most obstacle points, and the most waypoints.
pub(super) const MAX_POINTS: usize = 100_000;

/// A number above 0 and at most `max`.
pub(super) fn positive(doc: &Document, a: &Attr, max: f32) -> Result<f32> {
    let v = a.f32(doc)?;
    if !(v > 0.0 && v <= max) {
        return Err(doc.error(
            a.pos,
            format!("'{}' is {v}; it must be above 0 and at most {max}", a.name),
        ));
    }
    Ok(v)
}

pub(super) fn within(doc: &Document, a: &Attr, lo: f32, hi: f32) -> Result<f32> {
    let v = a.f32(doc)?;
    if !(lo..=hi).contains(&v) {
        return Err(doc.error(
            a.pos,
            format!("'{}' is {v}; it must be from {lo} to {hi}", a.name),
        ));
    }
    Ok(v)
}

pub(super) fn whole(doc: &Document, a: &Attr, lo: usize, hi: usize) -> Result<usize> {
    a.value
        .trim()
        .parse::<usize>()
        .ok()
        .filter(|v| (lo..=hi).contains(v))
        .ok_or_else(|| {
            doc.error(
                a.pos,
                format!(
                    "'{}' is {}; it must be a whole number from {lo} to {hi}",
                    a.name,
                    crate::error::quoted(&a.value)
                ),
            )
        })
}

/// A reach bound on scenario coordinates, metres.
const MAX_COORDINATE: f32 = 1e5;

pub(super) fn point(doc: &Document, a: &Attr) -> Result<Vec2> {
    let [x, z] = a.floats::<2>(doc)?;
    check_reach(doc, a, x, z)?;
    Ok(Vec2::new(x, z))
}

pub(super) fn check_reach(doc: &Document, a: &Attr, x: f32, z: f32) -> Result<()> {
    if x.abs() > MAX_COORDINATE || z.abs() > MAX_COORDINATE {
        return Err(doc.error(
            a.pos,
            format!(
                "'{}': ({x}, {z}) lies beyond {MAX_COORDINATE} m of the origin",
                a.name
            ),
        ));
    }
    Ok(())
}

/// `x z, x z, ...`.
/// `x z` points and `x z | x z` portals, separated by commas.
pub(super) fn waypoints(doc: &Document, a: &Attr) -> Result<Vec<Waypoint>> {
    let mut out = Vec::new();
    for (k, item) in a.value.split(',').enumerate() {
        let ends: Option<Vec<Vec2>> = item
            .split('|')
            .map(|end| {
                let nums: Option<Vec<f32>> = end
                    .split_whitespace()
                    .map(|n| n.parse::<f32>().ok().filter(|v| v.is_finite()))
                    .collect();
                match nums.as_deref() {
                    Some([x, z]) => Some(Vec2::new(*x, *z)),
                    _ => None,
                }
            })
            .collect();
        let waypoint = match ends.as_deref() {
            Some([p]) => Waypoint::point(*p),
            Some([from, to]) if from != to => Waypoint::portal(*from, *to),
            _ => {
                return Err(doc.error(
                    a.pos,
                    format!(
                        "'{}': waypoint {} is {}; give a point as 'x z' or a portal (a door's opening) as 'x z | x z', two different ends, waypoints separated by commas",
                        a.name,
                        k + 1,
                        crate::error::quoted(item.trim())
                    ),
                ))
            }
        };
        for end in [waypoint.at - waypoint.across, waypoint.at + waypoint.across] {
            check_reach(doc, a, end.x, end.y)?;
        }
        out.push(waypoint);
        if out.len() > MAX_POINTS {
            return Err(doc.error(a.pos, format!("more than {MAX_POINTS} waypoints")));
        }
    }
    Ok(out)
}

pub(super) fn points(doc: &Document, a: &Attr) -> Result<Vec<Vec2>> {
    let mut out = Vec::new();
    for (k, pair) in a.value.split(',').enumerate() {
        let nums: Vec<&str> = pair.split_whitespace().collect();
        let parsed: Option<Vec<f32>> = nums
            .iter()
            .map(|n| n.parse::<f32>().ok().filter(|v| v.is_finite()))
            .collect();
        match parsed.as_deref() {
            Some([x, z]) => {
                check_reach(doc, a, *x, *z)?;
                out.push(Vec2::new(*x, *z));
            }
            _ => {
                return Err(doc.error(
                    a.pos,
                    format!(
                        "'{}': point {} is {}; give each point as two numbers 'x z', points separated by commas",
                        a.name,
                        k + 1,
                        crate::error::quoted(pair.trim())
                    ),
                ))
            }
        }
        if out.len() > MAX_POINTS {
            return Err(doc.error(a.pos, format!("more than {MAX_POINTS} points")));
        }
    }
    Ok(out)
}

/// Twice the polygon's signed area in the (x, z) plane: positive anticlockwise.
pub(super) fn signed_area(points: &[Vec2]) -> f32 {
    let n = points.len();
    (0..n)
        .map(|i| {
            let (a, b) = (points[i], points[(i + 1) % n]);
            a.x * b.y - b.x * a.y
        })
        .sum()
}
