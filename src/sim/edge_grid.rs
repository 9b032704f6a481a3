//! A uniform grid over the obstacle edges: each cell lists the edges whose bounding box
//! overlaps it, so that the queries of a step (edges near an agent, whether a point is
//! blocked, whether a line of sight is clear, the push out of a wall) look at the edges about
//! the agent instead of every edge of the scenario. The candidates come out in edge order,
//! so that every query gives exactly what a scan of all the edges gives. The GPU's step walks
//! the same table (`shaders/include/sim_state.wgsl`), visiting each edge in the first cell of
//! the range that holds it.

use glam::Vec2;

/// The most cells along a side of the grid.
const MAX_CELLS_PER_SIDE: usize = 1024;

/// Edges (by first vertex) in cells, as a compressed table: cell `c` holds
/// `edges[starts[c]..starts[c + 1]]`, in edge order.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeGrid {
    pub origin: Vec2,
    pub cell: f32,
    pub cols: usize,
    pub rows: usize,
    pub starts: Vec<u32>,
    pub edges: Vec<u32>,
    /// Per edge, the first cell that holds it: its row in the high 16 bits, its column in the
    /// low.
    pub firsts: Vec<u32>,
}

/// A range of cells, both ends included; empty when `c0 > c1` or `r0 > r1`.
#[derive(Debug, Clone, Copy)]
struct Cells {
    c0: i64,
    c1: i64,
    r0: i64,
    r1: i64,
}

impl EdgeGrid {
    /// The grid over the edges `(a, b)`, with about one cell per edge over their bounds.
    pub fn build(edges: &[(Vec2, Vec2)]) -> EdgeGrid {
        EdgeGrid::with_side(edges, MAX_CELLS_PER_SIDE)
    }

    /// The grid over the edges with at most `max_side` cells a side (1: a single cell, a scan
    /// of every edge), and fewer where the edges would be listed in more than
    /// [`max_listed`] cells in all (long edges across a fine grid).
    pub fn with_side(edges: &[(Vec2, Vec2)], max_side: usize) -> EdgeGrid {
        let mut side = max_side.clamp(1, MAX_CELLS_PER_SIDE);
        loop {
            let grid = EdgeGrid::empty(edges, side);
            let listed: u64 = edges
                .iter()
                .map(|(a, b)| grid.cells_of(a.min(*b), a.max(*b)).len())
                .sum();
            if listed <= max_listed(edges.len()) || side == 1 {
                return grid.filled(edges);
            }
            side /= 2;
        }
    }

    /// The grid's cells over the edges' bounds, with no edge listed yet.
    fn empty(edges: &[(Vec2, Vec2)], max_side: usize) -> EdgeGrid {
        let (min, max) = edges.iter().fold(
            (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY)),
            |(lo, hi), (a, b)| (lo.min(a.min(*b)), hi.max(a.max(*b))),
        );
        let (min, max) = if edges.is_empty() {
            (Vec2::ZERO, Vec2::ZERO)
        } else {
            (min, max)
        };
        let size = (max - min).max(Vec2::splat(1e-3));
        let side = max_side as f32;
        // Cells of at least size / (side - 0.5), so that the far corner lies inside the last
        // cell and no edge falls off the grid.
        let cell = (size.x * size.y / edges.len().max(1) as f32)
            .sqrt()
            .max(size.x / (side - 0.5))
            .max(size.y / (side - 0.5))
            .max(1e-3);
        EdgeGrid {
            origin: min,
            cell,
            cols: ((size.x / cell).floor() as usize + 1).min(max_side),
            rows: ((size.y / cell).floor() as usize + 1).min(max_side),
            starts: Vec::new(),
            edges: Vec::new(),
            firsts: Vec::with_capacity(edges.len()),
        }
    }

    /// The grid with the edges listed in their cells (a counting sort by cell).
    fn filled(mut self, edges: &[(Vec2, Vec2)]) -> EdgeGrid {
        let cols = self.cols;
        let mut counts = vec![0u32; cols * self.rows + 1];
        for (a, b) in edges {
            let cells = self.cells_of(a.min(*b), a.max(*b));
            cells.for_each(cols, |c| counts[c] += 1);
            self.firsts
                .push(((cells.r0 as u32) << 16) | cells.c0 as u32);
        }
        let mut total = 0;
        for c in counts.iter_mut() {
            let n = *c;
            *c = total;
            total += n;
        }
        self.edges = vec![0; total as usize];
        let mut next = counts.clone();
        for (e, (a, b)) in edges.iter().enumerate() {
            self.cells_of(a.min(*b), a.max(*b)).for_each(cols, |c| {
                self.edges[next[c] as usize] = e as u32;
                next[c] += 1;
            });
        }
        self.starts = counts;
        self
    }

    fn column(&self, x: f32) -> i64 {
        ((x - self.origin.x) / self.cell).floor() as i64
    }

    fn row(&self, z: f32) -> i64 {
        ((z - self.origin.y) / self.cell).floor() as i64
    }

    /// The cells that a box from `lo` to `hi` overlaps, within the grid.
    fn cells_of(&self, lo: Vec2, hi: Vec2) -> Cells {
        Cells {
            c0: self.column(lo.x).max(0),
            c1: self.column(hi.x).min(self.cols as i64 - 1),
            r0: self.row(lo.y).max(0),
            r1: self.row(hi.y).min(self.rows as i64 - 1),
        }
    }

    fn cell_edges(&self, c: usize) -> &[u32] {
        &self.edges[self.starts[c] as usize..self.starts[c + 1] as usize]
    }

    /// The edges listed in `cells`, each once, in order.
    fn gather(&self, cells: impl IntoIterator<Item = Cells>, out: &mut Vec<u32>) {
        out.clear();
        for range in cells {
            range.for_each(self.cols, |c| out.extend_from_slice(self.cell_edges(c)));
        }
        out.sort_unstable();
        out.dedup();
    }

    /// The edges that may come within `reach` of `p`, in order.
    pub fn near(&self, p: Vec2, reach: f32, out: &mut Vec<u32>) {
        let r = Vec2::splat(reach.max(0.0));
        self.gather([self.cells_of(p - r, p + r)], out);
    }

    /// The edges that may cross the ray from `p` towards +x, in order.
    pub fn ray_right(&self, p: Vec2, out: &mut Vec<u32>) {
        self.gather([self.cells_of(p, Vec2::new(f32::INFINITY, p.y))], out);
    }

    /// The edges that may cross the segment from `a` to `b` or come within `reach` of it, in
    /// order: those of the cells within `reach` of points along it at most a cell apart.
    pub fn along(&self, a: Vec2, b: Vec2, reach: f32, out: &mut Vec<u32>) {
        let samples = ((b - a).length() / self.cell).ceil().min(1e6) as usize + 1;
        let half = Vec2::splat(self.cell + reach.max(0.0));
        self.gather(
            (0..=samples).map(|k| {
                let at = a.lerp(b, k as f32 / samples as f32);
                self.cells_of(at - half, at + half)
            }),
            out,
        );
    }
}

/// The most entries the cells of a grid over `edges` edges may list: a long wall across a
/// fine grid is listed in every cell it spans, and enough of them would exhaust memory.
pub fn max_listed(edges: usize) -> u64 {
    8 * edges as u64 + (1 << 20)
}

impl Cells {
    /// How many cells the range holds.
    fn len(self) -> u64 {
        ((self.c1 - self.c0 + 1).max(0) * (self.r1 - self.r0 + 1).max(0)) as u64
    }

    fn for_each(self, cols: usize, mut f: impl FnMut(usize)) {
        for r in self.r0..=self.r1 {
            for c in self.c0..=self.c1 {
                f(r as usize * cols + c as usize);
            }
        }
    }
}
