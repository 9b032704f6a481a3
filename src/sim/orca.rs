//! Optimal reciprocal collision avoidance, as RVO2 (van den Berg, Guy, Snape, Lin, Manocha)
//! computes it: per agent, one half-plane of permitted velocities per neighbour and per nearby
//! obstacle edge, and the velocity nearest the preferred one inside all of them and the speed
//! limit, by a 2-D linear program; when the half-planes leave nothing, the 3-D program that
//! least violates the agents' (not the obstacles') half-planes. The arithmetic follows RVO2's
//! `Agent.cpp` line for line, in f32, so that the compute shader can follow this.

use glam::Vec2;

use super::edge_grid::EdgeGrid;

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

/// `a.x b.y - a.y b.x`: positive when `b` is anticlockwise of `a`.
fn det(a: Vec2, b: Vec2) -> f32 {
    a.x * b.y - a.y * b.x
}

/// A vertex of an obstacle polygon, with the edge from it to the next vertex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleVertex {
    pub point: Vec2,
    /// Unit direction of the edge to the next vertex.
    pub unit_dir: Vec2,
    /// Whether the polygon turns left (or goes straight) here.
    pub convex: bool,
    /// Indices of the next and previous vertex in [`Obstacles::vertices`].
    pub next: usize,
    pub prev: usize,
}

/// Static obstacles: polygons (vertices anticlockwise, agents outside) and open polylines of two
/// points (a wall, both sides blocked).
#[derive(Debug, Clone, Default)]
pub struct Obstacles {
    pub vertices: Vec<ObstacleVertex>,
    /// The edges in cells, made at the first query after the last [`Obstacles::add`]; `None`
    /// where there are so few edges that a scan of them all is quicker.
    grid: std::sync::OnceLock<Option<EdgeGrid>>,
}

impl PartialEq for Obstacles {
    fn eq(&self, other: &Obstacles) -> bool {
        self.vertices == other.vertices
    }
}

/// Up to this many edges, queries scan them all.
pub const SCAN_EDGES: usize = 64;

impl Obstacles {
    /// The edges `(point, next point)`, by first vertex.
    pub fn edges(&self) -> Vec<(Vec2, Vec2)> {
        self.vertices
            .iter()
            .map(|v| (v.point, self.vertices[v.next].point))
            .collect()
    }

    /// The edge from vertex `i` to the next.
    pub fn edge(&self, i: usize) -> (Vec2, Vec2) {
        let v = &self.vertices[i];
        (v.point, self.vertices[v.next].point)
    }

    /// Calls `visit` with the edges (by first vertex) that `query` finds in the grid, or with
    /// every edge where there is no grid, in order.
    fn candidates(
        &self,
        query: impl FnOnce(&EdgeGrid, &mut Vec<u32>),
        mut visit: impl FnMut(usize) -> bool,
    ) -> bool {
        let grid = self.grid.get_or_init(|| {
            (self.vertices.len() > SCAN_EDGES).then(|| EdgeGrid::build(&self.edges()))
        });
        match grid {
            None => (0..self.vertices.len()).all(visit),
            Some(grid) => {
                let mut found = Vec::new();
                query(grid, &mut found);
                found.into_iter().all(|e| visit(e as usize))
            }
        }
    }

    /// Adds a polygon of at least two points (two: a wall segment), anticlockwise.
    pub fn add(&mut self, points: &[Vec2]) {
        self.grid = std::sync::OnceLock::new();
        let first = self.vertices.len();
        let n = points.len();
        for (k, &point) in points.iter().enumerate() {
            let next = points[(k + 1) % n];
            let prev = points[(k + n - 1) % n];
            let convex = n == 2 || left_of(prev, point, next) >= 0.0;
            self.vertices.push(ObstacleVertex {
                point,
                unit_dir: (next - point).normalize(),
                convex,
                next: first + (k + 1) % n,
                prev: first + (k + n - 1) % n,
            });
        }
    }

    /// The edges (by first vertex) within `range` of `position` that face it (it is on their
    /// right, outside), nearest first, as RVO2's obstacle query gives them; at most the
    /// [`MAX_EDGES`] nearest.
    pub fn near(&self, position: Vec2, range: f32, out: &mut Vec<(f32, usize)>) {
        out.clear();
        let range_sq = range * range;
        self.candidates(
            |grid, found| grid.near(position, range, found),
            |i| {
                let v = &self.vertices[i];
                let next = self.vertices[v.next].point;
                let side = left_of(v.point, next, position);
                let line_sq = side * side / (next - v.point).length_squared();
                if line_sq >= range_sq || side >= 0.0 {
                    return true;
                }
                let d = dist_sq_point_segment(v.point, next, position);
                if d < range_sq {
                    let at = out.partition_point(|&(e, _)| e <= d);
                    if at < MAX_EDGES {
                        out.insert(at, (d, i));
                        out.truncate(MAX_EDGES);
                    }
                }
                true
            },
        );
    }

    /// Whether `p` lies inside a polygon of three or more vertices, or within `margin` of an
    /// edge.
    pub fn blocks(&self, p: Vec2, margin: f32) -> bool {
        let clear = self.candidates(
            |grid, found| grid.near(p, margin, found),
            |i| {
                let v = &self.vertices[i];
                dist_sq_point_segment(v.point, self.vertices[v.next].point, p) >= margin * margin
            },
        );
        if !clear {
            return true;
        }
        // Inside a polygon: the ray from `p` to +x crosses its edges an odd number of times.
        let mut inside = false;
        self.candidates(
            |grid, found| grid.ray_right(p, found),
            |i| {
                let v = &self.vertices[i];
                // A two-point wall has no inside: its one vertex's next is its previous.
                if v.next != v.prev {
                    let (a, b) = (v.point, self.vertices[v.next].point);
                    if (a.y > p.y) != (b.y > p.y)
                        && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x)
                    {
                        inside = !inside;
                    }
                }
                true
            },
        );
        inside
    }
}

impl Obstacles {
    /// Whether the segment from `a` to `b` crosses no obstacle edge.
    pub fn sees(&self, a: Vec2, b: Vec2) -> bool {
        self.clear_way(a, b, 0.0)
    }

    /// Whether a disc of `radius` can go straight from `a` to `b`: the segment crosses no
    /// edge and comes no nearer than `radius` to one it is nearer to between its ends than at
    /// both (a disc pressed to a wall may walk along it; one at a door's post may not cut
    /// past it).
    pub fn clear_way(&self, a: Vec2, b: Vec2, radius: f32) -> bool {
        self.candidates(
            |grid, found| grid.along(a, b, radius, found),
            |i| {
                let v = &self.vertices[i];
                let (c, d) = (v.point, self.vertices[v.next].point);
                if left_of(c, d, a) * left_of(c, d, b) < 0.0
                    && left_of(a, b, c) * left_of(a, b, d) < 0.0
                {
                    return false;
                }
                let ends = dist_sq_point_segment(c, d, a).min(dist_sq_point_segment(c, d, b));
                let between = dist_sq_point_segment(a, b, c).min(dist_sq_point_segment(a, b, d));
                !(between < radius * radius && between.sqrt() < ends.sqrt() - CLEARANCE_SLACK)
            },
        )
    }

    /// How far to move a disc of `radius` at `p` so that it overlaps no edge: the sum over
    /// the edges it overlaps of the push out along each edge's normal (from the nearest point).
    pub fn push_out(&self, p: Vec2, radius: f32) -> Vec2 {
        let mut push = Vec2::ZERO;
        self.candidates(
            |grid, found| grid.near(p, radius, found),
            |i| {
                let v = &self.vertices[i];
                let b = self.vertices[v.next].point;
                let a = v.point;
                let r = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
                let nearest = a + r * (b - a);
                let d = (p - nearest).length();
                if d < radius && d > 0.0 {
                    push += (p - nearest) / d * (radius - d);
                }
                true
            },
        );
        push
    }
}

/// How much nearer than at its ends [`Obstacles::clear_way`] lets a path come to an edge,
/// metres: rounding, not geometry.
pub const CLEARANCE_SLACK: f32 = 1e-3;

/// `det(a - c, b - a)`: positive when `c` is on the left of the line from `a` to `b`.
pub fn left_of(a: Vec2, b: Vec2, c: Vec2) -> f32 {
    det(a - c, b - a)
}

fn dist_sq_point_segment(a: Vec2, b: Vec2, c: Vec2) -> f32 {
    let r = (c - a).dot(b - a) / (b - a).length_squared();
    if r < 0.0 {
        (c - a).length_squared()
    } else if r > 1.0 {
        (c - b).length_squared()
    } else {
        (c - (a + r * (b - a))).length_squared()
    }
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
