//! Optimal reciprocal collision avoidance, as RVO2 (van den Berg, Guy, Snape, Lin, Manocha)
//! computes it: per agent, one half-plane of permitted velocities per neighbour and per nearby
//! obstacle edge, and the velocity nearest the preferred one inside all of them and the speed
//! limit, by a 2-D linear program; when the half-planes leave nothing, the 3-D program that
//! least violates the agents' (not the obstacles') half-planes. The arithmetic follows RVO2's
//! `Agent.cpp` line for line, in f32, so that the compute shader can follow this.

use glam::Vec2;

use super::obstacles::{det, Obstacles};

/// The most neighbours and obstacle edges an agent avoids (the compute shader's arrays hold
/// this many).
pub const MAX_NEIGHBORS: usize = 32;
pub const MAX_EDGES: usize = 32;

/// Two lines closer to parallel than this (the determinant of their directions) are parallel.
const EPSILON: f32 = 1e-5;

/// A half-plane of velocities: those on the left of `direction` through `point`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    pub point: Vec2,
    /// Unit length.
    pub direction: Vec2,
}

/// How an agent looks ahead.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrcaParams {
    /// Seconds ahead within which a collision with another agent is avoided.
    pub time_horizon: f32,
    /// The same for obstacles.
    pub time_horizon_obst: f32,
    /// The simulation step, seconds (for agents already overlapping).
    pub dt: f32,
}

/// One agent as ORCA sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrcaAgent {
    pub position: Vec2,
    pub velocity: Vec2,
    pub radius: f32,
}

/// Scratch space for [`new_velocity`], kept between agents so that a step allocates nothing.
#[derive(Default)]
pub struct OrcaScratch {
    lines: Vec<Line>,
    projected: Vec<Line>,
}

/// The new velocity of `me`: nearest `preferred` within `max_speed` and the half-planes of its
/// `neighbours` (nearest first) and of the obstacle edges `edges` (nearest first).
#[allow(clippy::too_many_arguments)]
pub fn new_velocity(
    me: &OrcaAgent,
    preferred: Vec2,
    max_speed: f32,
    neighbours: impl Iterator<Item = OrcaAgent>,
    obstacles: &Obstacles,
    edges: &[(f32, usize)],
    params: &OrcaParams,
    scratch: &mut OrcaScratch,
) -> Vec2 {
    let lines = &mut scratch.lines;
    lines.clear();
    obstacle_lines(me, obstacles, edges, params, lines);
    let obstacle_count = lines.len();
    let inv_horizon = 1.0 / params.time_horizon;
    for other in neighbours {
        lines.push(agent_line(me, &other, inv_horizon, params.dt));
    }
    let mut result = Vec2::ZERO;
    let fail = linear_program2(lines, max_speed, preferred, false, &mut result);
    if fail < lines.len() {
        linear_program3(
            lines,
            obstacle_count,
            fail,
            max_speed,
            &mut result,
            &mut scratch.projected,
        );
    }
    result
}

/// The half-plane of velocities that avoid `other` for the time horizon, taking half the
/// avoidance (reciprocity); overlapping agents separate within one step.
fn agent_line(me: &OrcaAgent, other: &OrcaAgent, inv_horizon: f32, dt: f32) -> Line {
    let relative_position = other.position - me.position;
    let relative_velocity = me.velocity - other.velocity;
    let dist_sq = relative_position.length_squared();
    let combined_radius = me.radius + other.radius;
    let combined_radius_sq = combined_radius * combined_radius;
    let direction;
    let u;
    if dist_sq > combined_radius_sq {
        // Vector from the cut-off centre to the relative velocity.
        let w = relative_velocity - inv_horizon * relative_position;
        let w_length_sq = w.length_squared();
        let dot1 = w.dot(relative_position);
        if dot1 < 0.0 && dot1 * dot1 > combined_radius_sq * w_length_sq {
            // Project on the cut-off circle.
            let w_length = w_length_sq.sqrt();
            let unit_w = w / w_length;
            direction = Vec2::new(unit_w.y, -unit_w.x);
            u = (combined_radius * inv_horizon - w_length) * unit_w;
        } else {
            // Project on the legs.
            let leg = (dist_sq - combined_radius_sq).sqrt();
            let (p, r) = (relative_position, combined_radius);
            direction = if det(relative_position, w) > 0.0 {
                Vec2::new(p.x * leg - p.y * r, p.x * r + p.y * leg) / dist_sq
            } else {
                -Vec2::new(p.x * leg + p.y * r, -p.x * r + p.y * leg) / dist_sq
            };
            let dot2 = relative_velocity.dot(direction);
            u = dot2 * direction - relative_velocity;
        }
    } else {
        // Already overlapping: project on the cut-off circle of one time step.
        let inv_dt = 1.0 / dt;
        let w = relative_velocity - inv_dt * relative_position;
        let w_length = w.length();
        let unit_w = w / w_length;
        direction = Vec2::new(unit_w.y, -unit_w.x);
        u = (combined_radius * inv_dt - w_length) * unit_w;
    }
    Line {
        point: me.velocity + 0.5 * u,
        direction,
    }
}

/// RVO2's obstacle half-planes, for the edges near the agent, nearest first; an edge whose
/// velocity obstacle earlier lines already cover adds none.
fn obstacle_lines(
    me: &OrcaAgent,
    obstacles: &Obstacles,
    edges: &[(f32, usize)],
    params: &OrcaParams,
    lines: &mut Vec<Line>,
) {
    let inv_horizon = 1.0 / params.time_horizon_obst;
    let radius = me.radius;
    let radius_sq = radius * radius;
    let v = &obstacles.vertices;
    for &(_, first) in edges {
        let mut o1 = first;
        let mut o2 = v[o1].next;
        let rel1 = v[o1].point - me.position;
        let rel2 = v[o2].point - me.position;
        let covered = lines.iter().any(|l| {
            det(inv_horizon * rel1 - l.point, l.direction) - inv_horizon * radius >= -EPSILON
                && det(inv_horizon * rel2 - l.point, l.direction) - inv_horizon * radius >= -EPSILON
        });
        if covered {
            continue;
        }
        let dist_sq1 = rel1.length_squared();
        let dist_sq2 = rel2.length_squared();
        let obstacle_vector = v[o2].point - v[o1].point;
        let s = (-rel1).dot(obstacle_vector) / obstacle_vector.length_squared();
        let dist_sq_line = (-rel1 - s * obstacle_vector).length_squared();
        let towards = |rel: Vec2| Line {
            point: Vec2::ZERO,
            direction: Vec2::new(-rel.y, rel.x).normalize(),
        };
        if s < 0.0 && dist_sq1 <= radius_sq {
            // Colliding with the left vertex; ignored when it is not convex.
            if v[o1].convex {
                lines.push(towards(rel1));
            }
            continue;
        } else if s > 1.0 && dist_sq2 <= radius_sq {
            // Colliding with the right vertex; ignored when it is not convex or the next edge
            // takes care of it.
            if v[o2].convex && det(rel2, v[o2].unit_dir) >= 0.0 {
                lines.push(towards(rel2));
            }
            continue;
        } else if (0.0..1.0).contains(&s) && dist_sq_line <= radius_sq {
            // Colliding with the edge.
            lines.push(Line {
                point: Vec2::ZERO,
                direction: -v[o1].unit_dir,
            });
            continue;
        }
        // No collision: the legs. Seen obliquely, both come from one vertex; at a non-convex
        // vertex a leg extends the cut-off line.
        let leg_dirs = |rel: Vec2, dist_sq: f32| {
            let leg = (dist_sq - radius_sq).sqrt();
            (
                Vec2::new(rel.x * leg - rel.y * radius, rel.x * radius + rel.y * leg) / dist_sq,
                Vec2::new(rel.x * leg + rel.y * radius, -rel.x * radius + rel.y * leg) / dist_sq,
            )
        };
        let (mut left_leg, mut right_leg);
        if s < 0.0 && dist_sq_line <= radius_sq {
            if !v[o1].convex {
                continue;
            }
            o2 = o1;
            (left_leg, right_leg) = leg_dirs(rel1, dist_sq1);
        } else if s > 1.0 && dist_sq_line <= radius_sq {
            if !v[o2].convex {
                continue;
            }
            o1 = o2;
            (left_leg, right_leg) = leg_dirs(rel2, dist_sq2);
        } else {
            left_leg = if v[o1].convex {
                leg_dirs(rel1, dist_sq1).0
            } else {
                -v[o1].unit_dir
            };
            right_leg = if v[o2].convex {
                leg_dirs(rel2, dist_sq2).1
            } else {
                v[o1].unit_dir
            };
        }
        // A leg never points into the neighbouring edge at a convex vertex: it takes that
        // edge's cut-off line instead, and a velocity projected on such a foreign leg adds no
        // constraint.
        let left_neighbour = v[o1].prev;
        let mut left_foreign = false;
        let mut right_foreign = false;
        if v[o1].convex && det(left_leg, -v[left_neighbour].unit_dir) >= 0.0 {
            left_leg = -v[left_neighbour].unit_dir;
            left_foreign = true;
        }
        if v[o2].convex && det(right_leg, v[o2].unit_dir) <= 0.0 {
            right_leg = v[o2].unit_dir;
            right_foreign = true;
        }
        let left_cutoff = inv_horizon * (v[o1].point - me.position);
        let right_cutoff = inv_horizon * (v[o2].point - me.position);
        let cutoff_vec = right_cutoff - left_cutoff;
        let same = o1 == o2;
        let t = if same {
            0.5
        } else {
            (me.velocity - left_cutoff).dot(cutoff_vec) / cutoff_vec.length_squared()
        };
        let t_left = (me.velocity - left_cutoff).dot(left_leg);
        let t_right = (me.velocity - right_cutoff).dot(right_leg);
        let on_circle = |cutoff: Vec2| {
            let unit_w = (me.velocity - cutoff).normalize();
            Line {
                direction: Vec2::new(unit_w.y, -unit_w.x),
                point: cutoff + radius * inv_horizon * unit_w,
            }
        };
        if (t < 0.0 && t_left < 0.0) || (same && t_left < 0.0 && t_right < 0.0) {
            lines.push(on_circle(left_cutoff));
            continue;
        } else if t > 1.0 && t_right < 0.0 {
            lines.push(on_circle(right_cutoff));
            continue;
        }
        // Project on the left leg, the right leg or the cut-off line, whichever is nearest.
        let dist_cutoff = if !(0.0..=1.0).contains(&t) || same {
            f32::INFINITY
        } else {
            (me.velocity - (left_cutoff + t * cutoff_vec)).length_squared()
        };
        let dist_left = if t_left < 0.0 {
            f32::INFINITY
        } else {
            (me.velocity - (left_cutoff + t_left * left_leg)).length_squared()
        };
        let dist_right = if t_right < 0.0 {
            f32::INFINITY
        } else {
            (me.velocity - (right_cutoff + t_right * right_leg)).length_squared()
        };
        let along = |direction: Vec2, cutoff: Vec2| Line {
            direction,
            point: cutoff + radius * inv_horizon * Vec2::new(-direction.y, direction.x),
        };
        if dist_cutoff <= dist_left && dist_cutoff <= dist_right {
            lines.push(along(-v[o1].unit_dir, left_cutoff));
        } else if dist_left <= dist_right {
            if !left_foreign {
                lines.push(along(left_leg, left_cutoff));
            }
        } else if !right_foreign {
            lines.push(along(-right_leg, right_cutoff));
        }
    }
}

/// The best point on line `line_no` within the speed circle and the lines before it, or
/// `None` when there is none.
fn linear_program1(
    lines: &[Line],
    line_no: usize,
    radius: f32,
    opt_velocity: Vec2,
    direction_opt: bool,
) -> Option<Vec2> {
    let line = lines[line_no];
    let dot = line.point.dot(line.direction);
    let discriminant = dot * dot + radius * radius - line.point.length_squared();
    if discriminant < 0.0 {
        // The speed circle rules out the whole line.
        return None;
    }
    let sqrt_discriminant = discriminant.sqrt();
    let mut t_left = -dot - sqrt_discriminant;
    let mut t_right = -dot + sqrt_discriminant;
    for other in &lines[..line_no] {
        let denominator = det(line.direction, other.direction);
        let numerator = det(other.direction, line.point - other.point);
        if denominator.abs() <= EPSILON {
            // (Nearly) parallel lines.
            if numerator < 0.0 {
                return None;
            }
            continue;
        }
        let t = numerator / denominator;
        if denominator >= 0.0 {
            t_right = t_right.min(t);
        } else {
            t_left = t_left.max(t);
        }
        if t_left > t_right {
            return None;
        }
    }
    let at = |t: f32| line.point + t * line.direction;
    Some(if direction_opt {
        if opt_velocity.dot(line.direction) > 0.0 {
            at(t_right)
        } else {
            at(t_left)
        }
    } else {
        let t = line.direction.dot(opt_velocity - line.point);
        if t < t_left {
            at(t_left)
        } else if t > t_right {
            at(t_right)
        } else {
            at(t)
        }
    })
}

/// The velocity nearest `opt_velocity` (or, with `direction_opt`, farthest along it) within the
/// speed circle and every line; returns the number of lines it satisfied in order (all of
/// them, or the first that left no room).
fn linear_program2(
    lines: &[Line],
    radius: f32,
    opt_velocity: Vec2,
    direction_opt: bool,
    result: &mut Vec2,
) -> usize {
    *result = if direction_opt {
        opt_velocity * radius
    } else if opt_velocity.length_squared() > radius * radius {
        opt_velocity.normalize() * radius
    } else {
        opt_velocity
    };
    for (i, line) in lines.iter().enumerate() {
        if det(line.direction, line.point - *result) > 0.0 {
            match linear_program1(lines, i, radius, opt_velocity, direction_opt) {
                Some(r) => *result = r,
                None => return i,
            }
        }
    }
    lines.len()
}

/// When the lines leave nothing: the velocity that least violates the agents' lines (from
/// `begin`), keeping the obstacles' (the first `obstacle_count`) as hard.
fn linear_program3(
    lines: &[Line],
    obstacle_count: usize,
    begin: usize,
    radius: f32,
    result: &mut Vec2,
    projected: &mut Vec<Line>,
) {
    let mut distance = 0.0f32;
    for i in begin..lines.len() {
        if det(lines[i].direction, lines[i].point - *result) > distance {
            projected.clear();
            projected.extend_from_slice(&lines[..obstacle_count]);
            for j in obstacle_count..i {
                let determinant = det(lines[i].direction, lines[j].direction);
                let point = if determinant.abs() <= EPSILON {
                    if lines[i].direction.dot(lines[j].direction) > 0.0 {
                        // Parallel, the same way.
                        continue;
                    }
                    0.5 * (lines[i].point + lines[j].point)
                } else {
                    lines[i].point
                        + (det(lines[j].direction, lines[i].point - lines[j].point) / determinant)
                            * lines[i].direction
                };
                projected.push(Line {
                    point,
                    direction: (lines[j].direction - lines[i].direction).normalize(),
                });
            }
            let kept = *result;
            let towards = Vec2::new(-lines[i].direction.y, lines[i].direction.x);
            if linear_program2(projected, radius, towards, true, result) < projected.len() {
                // In principle impossible (the result is feasible here): floating-point
                // error, and the result stays.
                *result = kept;
            }
            distance = det(lines[i].direction, lines[i].point - *result);
        }
    }
}
