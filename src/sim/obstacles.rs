//! Static obstacles: polygons and walls, with the queries the step makes of them (the edges an
//! agent avoids, whether a way is clear, how far a disc overlaps them), on a grid of edges
//! once there are many. ORCA (`orca`) turns the nearby edges into half-planes.

use glam::Vec2;

use super::edge_grid::EdgeGrid;
use super::orca::MAX_EDGES;

/// `a.x b.y - a.y b.x`: positive when `b` is anticlockwise of `a`.
pub fn det(a: Vec2, b: Vec2) -> f32 {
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
