//! The hashed grid's neighbour queries against brute force: the K nearest within the range
//! (ties by index) and every agent within a reach, for crowds sparse and dense, on cell
//! boundaries and at negative coordinates.

use crowd::sim::neighbors::NeighborGrid;
use glam::Vec2;

/// Positions from a small deterministic generator: `n` in a square of side `side` about the
/// origin, every fourth snapped to the grid of `snap` metres (agents on cell boundaries, and
/// some at equal distances).
fn crowd(n: usize, side: f32, snap: f32, seed: u32) -> Vec<Vec2> {
    let mut h = seed;
    let mut unit = || {
        h = h.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (h >> 8) as f32 / (1u32 << 24) as f32
    };
    (0..n)
        .map(|k| {
            let p = (Vec2::new(unit(), unit()) - 0.5) * side;
            if k % 4 == 0 {
                (p / snap).round() * snap
            } else {
                p
            }
        })
        .collect()
}

fn brute_nearest(positions: &[Vec2], i: usize, k: usize, range: f32) -> Vec<(f32, u32)> {
    let mut all: Vec<(f32, u32)> = positions
        .iter()
        .enumerate()
        .filter(|&(j, _)| j != i)
        .map(|(j, q)| ((*q - positions[i]).length_squared(), j as u32))
        .filter(|&(d, _)| d < range * range)
        .collect();
    all.sort_by(|a, b| a.partial_cmp(b).unwrap());
    all.truncate(k);
    all
}

#[test]
fn the_k_nearest_are_those_brute_force_finds() {
    let mut grid = NeighborGrid::default();
    let mut found = Vec::new();
    // (agents, side, cell): dense (20 per cell), sparse (under one), and RVO2-like (11).
    for (n, side, cell, seed) in [
        (2000, 30.0, 3.0, 1),
        (500, 400.0, 15.0, 2),
        (3000, 250.0, 15.0, 3),
    ] {
        let positions = crowd(n, side, cell / 2.0, seed);
        grid.build(&positions, cell);
        for k in [1, 5, 10, 32] {
            for i in 0..n {
                grid.nearest(&positions, i, k, cell, &mut found);
                assert_eq!(
                    found,
                    brute_nearest(&positions, i, k, cell),
                    "agent {i} of {n}, k {k}, cell {cell}"
                );
            }
        }
    }
}

#[test]
fn within_visits_every_agent_in_reach_once() {
    let mut grid = NeighborGrid::default();
    let positions = crowd(1500, 40.0, 0.5, 4);
    let reach = 1.0;
    grid.build(&positions, reach);
    for i in 0..positions.len() {
        let mut seen = Vec::new();
        grid.within(positions[i], i, reach, |j, d| {
            assert_eq!(d, (positions[j] - positions[i]).length_squared());
            seen.push(j as u32);
        });
        seen.sort();
        let wanted: Vec<u32> = brute_nearest(&positions, i, usize::MAX, reach)
            .into_iter()
            .map(|(_, j)| j)
            .collect::<std::collections::BTreeSet<_>>()
            .into_iter()
            .collect();
        assert_eq!(seen, wanted, "agent {i}");
    }
}
