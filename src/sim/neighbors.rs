//! Neighbours from a uniform grid built every step by counting sort: cells of the neighbour
//! distance, hashed into a table (so that a sparse crowd over kilometres needs no grid of
//! kilometres), agents ordered by bucket; an agent's neighbours are the K nearest within the
//! distance in the 3 x 3 cells around it, ties broken by agent index, so that any backend that
//! builds the same table sees the same sets.

use glam::Vec2;

/// A corridor periodic along x: agents lie in `start..start + length` and what leaves one
/// end enters the other, so that an agent near one end has neighbours near the other.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Period {
    pub start: f32,
    pub length: f32,
}

impl Period {
    /// `x` brought into the period (the same arithmetic as the compute shader's).
    pub fn wrap(&self, x: f32) -> f32 {
        let from = x - self.start;
        let mut along = from - self.length * (from / self.length).floor();
        // Rounding can land a hair below the start on the end itself.
        if along >= self.length {
            along = 0.0;
        }
        self.start + along
    }

    /// The shortest way from one agent to another `d` away, across the ends if nearer
    /// (halves rounded up, as the compute shader rounds them).
    pub fn delta(&self, d: Vec2) -> Vec2 {
        Vec2::new(d.x - self.length * (d.x / self.length + 0.5).floor(), d.y)
    }

    /// The grid's cells across the period: whole cells of at least `cell`.
    pub fn columns(&self, cell: f32) -> i32 {
        ((self.length / cell).floor() as i32).max(1)
    }
}

/// The way from `p` to `q`, across a period's ends where nearer.
pub fn offset(period: Option<Period>, p: Vec2, q: Vec2) -> Vec2 {
    match period {
        Some(period) => period.delta(q - p),
        None => q - p,
    }
}

/// The hashed grid of one step.
#[derive(Debug, Default, Clone)]
pub struct NeighborGrid {
    cell: f32,
    /// Along a period: the cells across it, and their width (at least `cell`).
    period: Option<(Period, i32, f32)>,
    mask: u32,
    /// Per bucket, where its agents start in `order` (one more entry than buckets).
    starts: Vec<u32>,
    /// Agents, bucket by bucket, each bucket in agent order.
    order: Vec<u32>,
    /// Their positions in the same order, so that a bucket is read in one run of memory.
    sorted: Vec<Vec2>,
    buckets: Vec<u32>,
}

/// The 3 x 3 cells around an agent's, as offsets: its own first (its agents are the likeliest
/// nearest), then those sharing a side, then the corners.
const AROUND: [(i32, i32); 9] = [
    (0, 0),
    (0, -1),
    (-1, 0),
    (1, 0),
    (0, 1),
    (-1, -1),
    (1, -1),
    (-1, 1),
    (1, 1),
];

/// A cell is passed over by [`NeighborGrid::nearest`] when its nearest point is farther than
/// the K-th nearest found by this factor: the margin keeps rounding (of the cell an agent
/// falls in, and of the distances) from passing over a cell that holds a nearer agent.
const PASS_OVER: f32 = 1.0 + 1e-3;

/// The cell a position falls in.
pub fn cell_of(p: Vec2, cell: f32) -> (i32, i32) {
    ((p.x / cell).floor() as i32, (p.y / cell).floor() as i32)
}

/// The bucket of a cell in a table of `mask + 1` buckets.
fn bucket_of(cell: (i32, i32), mask: u32) -> u32 {
    ((cell.0 as u32).wrapping_mul(73_856_093) ^ (cell.1 as u32).wrapping_mul(19_349_663)) & mask
}

/// Buckets of the table for `agents` agents: at least twice as many, a power of two (the
/// compute shader's table is the same size).
pub fn table_size(agents: usize) -> usize {
    (2 * agents).next_power_of_two().max(64)
}

impl NeighborGrid {
    /// From the next build on, positions lie along `period` (or not).
    pub fn set_period(&mut self, period: Option<Period>) {
        self.period = period.map(|p| (p, 0, 0.0));
    }

    /// The cell a position falls in: along a period, counted from its start and wrapped.
    fn cell_at(&self, p: Vec2) -> (i32, i32) {
        match self.period {
            Some((period, columns, width)) => (
                (((p.x - period.start) / width).floor() as i32).rem_euclid(columns),
                (p.y / self.cell).floor() as i32,
            ),
            None => cell_of(p, self.cell),
        }
    }

    /// A cell's neighbour `dx` columns and `dy` rows away (across a period's ends).
    fn beside(&self, (cx, cy): (i32, i32), dx: i32, dy: i32) -> (i32, i32) {
        match self.period {
            Some((_, columns, _)) => ((cx + dx).rem_euclid(columns), cy + dy),
            None => (cx + dx, cy + dy),
        }
    }

    /// The way from `p` to `q` (across a period's ends where nearer).
    fn way(&self, p: Vec2, q: Vec2) -> Vec2 {
        offset(self.period.map(|(period, ..)| period), p, q)
    }

    /// Sorts `positions` into cells of side `cell` (the neighbour distance), in a table of
    /// [`table_size`] buckets. Along a period the cells are widened to fit it whole.
    pub fn build(&mut self, positions: &[Vec2], cell: f32) {
        let n = positions.len();
        let size = table_size(n);
        self.cell = cell;
        if let Some((period, ..)) = self.period {
            let columns = period.columns(cell);
            self.period = Some((period, columns, period.length / columns as f32));
        }
        self.mask = size as u32 - 1;
        let mut buckets = std::mem::take(&mut self.buckets);
        buckets.clear();
        buckets.extend(
            positions
                .iter()
                .map(|&p| bucket_of(self.cell_at(p), self.mask)),
        );
        self.buckets = buckets;
        // Count, prefix sum, scatter: the same three passes as the compute shader.
        self.starts.clear();
        self.starts.resize(size + 1, 0);
        for &b in &self.buckets {
            self.starts[b as usize + 1] += 1;
        }
        for b in 0..size {
            self.starts[b + 1] += self.starts[b];
        }
        self.order.clear();
        self.order.resize(n, 0);
        let mut fill = self.starts[..size].to_vec();
        self.sorted.clear();
        self.sorted.resize(n, Vec2::ZERO);
        for (i, &b) in self.buckets.iter().enumerate() {
            let at = fill[b as usize] as usize;
            self.order[at] = i as u32;
            self.sorted[at] = positions[i];
            fill[b as usize] += 1;
        }
    }

    /// The buckets of the 3 x 3 cells around `p`, each once (two cells may share one), as
    /// ranges of `order`: `runs[..count]`. Its own cell's comes first: its agents are the
    /// likeliest nearest, and once K are found the rest are mostly passed over.
    fn around(&self, p: Vec2) -> ([std::ops::Range<usize>; 9], usize) {
        let c = self.cell_at(p);
        let mut buckets = [0u32; 9];
        let mut runs: [std::ops::Range<usize>; 9] = Default::default();
        let mut count = 0;
        for (dx, dy) in AROUND {
            let b = bucket_of(self.beside(c, dx, dy), self.mask);
            let mut seen = false;
            for &earlier in &buckets[..count] {
                seen |= earlier == b;
            }
            let (start, end) = (self.starts[b as usize], self.starts[b as usize + 1]);
            if !seen && start < end {
                buckets[count] = b;
                runs[count] = start as usize..end as usize;
                count += 1;
            }
        }
        (runs, count)
    }

    /// Calls `visit(j, squared distance)` for every other agent within `range` (at most the
    /// cell size) of agent `i`, in no particular order.
    pub fn within(&self, p: Vec2, i: usize, range: f32, mut visit: impl FnMut(usize, f32)) {
        let range_sq = range * range;
        let (runs, count) = self.around(p);
        for run in runs[..count].iter().cloned() {
            for (&j, &q) in self.order[run.clone()].iter().zip(&self.sorted[run]) {
                let d = self.way(p, q).length_squared();
                if d < range_sq && j as usize != i {
                    visit(j as usize, d);
                }
            }
        }
    }

    /// The `k` nearest agents to agent `i` within `range` (at most the cell size), as
    /// (squared distance, agent), nearest first, ties by agent index, from the 3 x 3 cells
    /// around it (each bucket once, so that no agent is offered twice).
    pub fn nearest(
        &self,
        positions: &[Vec2],
        i: usize,
        k: usize,
        range: f32,
        out: &mut Vec<(f32, u32)>,
    ) {
        out.clear();
        if k == 0 {
            return;
        }
        debug_assert!(
            range <= self.cell,
            "the 3 x 3 cells hold every agent within range"
        );
        let p = positions[i];
        let mut range_sq = range * range;
        let (cx, cy) = self.cell_at(p);
        // How far the agent is from its cell's sides: the nearest a neighbouring cell comes.
        let (corner, size) = match self.period {
            Some((period, _, width)) => (
                Vec2::new(period.start + cx as f32 * width, cy as f32 * self.cell),
                Vec2::new(width, self.cell),
            ),
            None => (
                Vec2::new(cx as f32, cy as f32) * self.cell,
                Vec2::splat(self.cell),
            ),
        };
        let low = Vec2::new(
            self.period.map_or(p.x, |(period, ..)| period.wrap(p.x)),
            p.y,
        ) - corner;
        let high = size - low;
        let gap = |d: i32, low: f32, high: f32| match d {
            -1 => low.max(0.0),
            1 => high.max(0.0),
            _ => 0.0,
        };
        let mut visited = [u32::MAX; 9];
        for (slot, (dx, dy)) in AROUND.into_iter().enumerate() {
            let (gx, gy) = (gap(dx, low.x, high.x), gap(dy, low.y, high.y));
            if (gx * gx + gy * gy) >= range_sq * PASS_OVER {
                continue;
            }
            let b = bucket_of(self.beside((cx, cy), dx, dy), self.mask);
            // Two cells may share a bucket: it is read once.
            if visited[..slot].contains(&b) {
                continue;
            }
            visited[slot] = b;
            let run = self.starts[b as usize] as usize..self.starts[b as usize + 1] as usize;
            self.offer(p, i, k, run, &mut range_sq, out);
        }
    }

    /// Offers the agents of one bucket to the `k` nearest so far.
    fn offer(
        &self,
        p: Vec2,
        i: usize,
        k: usize,
        run: std::ops::Range<usize>,
        range_sq: &mut f32,
        out: &mut Vec<(f32, u32)>,
    ) {
        for (&j, &q) in self.order[run.clone()].iter().zip(&self.sorted[run]) {
            let d = self.way(p, q).length_squared();
            if d >= *range_sq || j as usize == i {
                continue;
            }
            // Into place from the end, as the shader does (no call to move memory).
            if out.len() == k {
                if out[k - 1] < (d, j) {
                    continue;
                }
                out[k - 1] = (d, j);
            } else {
                out.push((d, j));
            }
            let mut at = out.len() - 1;
            while at > 0 && (d, j) < out[at - 1] {
                out.swap(at, at - 1);
                at -= 1;
            }
            if out.len() == k {
                // Full: only agents as near as the K-th matter now.
                *range_sq = f32::from_bits(out[k - 1].0.to_bits() + 1).min(*range_sq);
            }
        }
    }
}
