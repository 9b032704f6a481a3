//! Neighbours from a uniform grid built every step by counting sort: cells of the neighbour
//! distance, hashed into a table (so that a sparse crowd over kilometres needs no grid of
//! kilometres), agents ordered by bucket; an agent's neighbours are the K nearest within the
//! distance in the 3 x 3 cells around it, ties broken by agent index, so that any backend that
//! builds the same table sees the same sets.

use glam::Vec2;

/// The hashed grid of one step.
#[derive(Debug, Default, Clone)]
pub struct NeighborGrid {
    cell: f32,
    mask: u32,
    /// Per bucket, where its agents start in `order` (one more entry than buckets).
    starts: Vec<u32>,
    /// Agents, bucket by bucket, each bucket in agent order.
    order: Vec<u32>,
    buckets: Vec<u32>,
}

/// The cell a position falls in.
pub fn cell_of(p: Vec2, cell: f32) -> (i32, i32) {
    ((p.x / cell).floor() as i32, (p.y / cell).floor() as i32)
}

/// The bucket of a cell in a table of `mask + 1` buckets.
pub fn bucket_of(cell: (i32, i32), mask: u32) -> u32 {
    ((cell.0 as u32).wrapping_mul(73_856_093) ^ (cell.1 as u32).wrapping_mul(19_349_663)) & mask
}

impl NeighborGrid {
    /// Sorts `positions` into cells of side `cell` (the neighbour distance), in a table of at
    /// least twice as many buckets as agents.
    pub fn build(&mut self, positions: &[Vec2], cell: f32) {
        let n = positions.len();
        let size = (2 * n).next_power_of_two().max(64);
        self.cell = cell;
        self.mask = size as u32 - 1;
        self.buckets.clear();
        self.buckets.extend(
            positions
                .iter()
                .map(|&p| bucket_of(cell_of(p, cell), self.mask)),
        );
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
        for (i, &b) in self.buckets.iter().enumerate() {
            self.order[fill[b as usize] as usize] = i as u32;
            fill[b as usize] += 1;
        }
    }

    /// The `k` nearest agents to agent `i` within `range` (at most the cell size), as
    /// (squared distance, agent), nearest first, ties by agent index.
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
        let p = positions[i];
        let (cx, cy) = cell_of(p, self.cell);
        let mut range_sq = range * range;
        let mut seen = [u32::MAX; 9];
        for (n, (dx, dy)) in (-1..=1)
            .flat_map(|dy| (-1..=1).map(move |dx| (dx, dy)))
            .enumerate()
        {
            let b = bucket_of((cx + dx, cy + dy), self.mask);
            // Two cells may share a bucket: scan it once.
            if seen[..n].contains(&b) {
                continue;
            }
            seen[n] = b;
            let (start, end) = (self.starts[b as usize], self.starts[b as usize + 1]);
            for &j in &self.order[start as usize..end as usize] {
                if j as usize == i {
                    continue;
                }
                let d = (positions[j as usize] - p).length_squared();
                if d >= range_sq {
                    continue;
                }
                let at = out.partition_point(|&(e, o)| (e, o) < (d, j));
                if at < k {
                    if out.len() == k {
                        out.pop();
                    }
                    out.insert(at, (d, j));
                    if out.len() == k {
                        // Full: only agents as near as the K-th matter now (RVO2 shrinks its
                        // range so too).
                        range_sq = f32::from_bits(out[k - 1].0.to_bits() + 1).min(range_sq);
                    }
                }
            }
        }
    }
}
