//! Where the groups start (blocks, discs, circles, hexagonal lattices, random placements with
//! a gap), their first goals, and the check that no agent starts in an obstacle or on another.

use glam::Vec2;

use crate::anim::crowd::SplitMix64;
use crate::sim::obstacles::Obstacles;

use super::draws::Draws;
use super::goals::HEADING_AHEAD;
use super::{Goals, Group, Placement, ScenarioError, Simulation};

pub(super) fn place(
    group: &Group,
    gi: usize,
    obstacles: &Obstacles,
    rng: &mut SplitMix64,
) -> Result<Vec<Vec2>, ScenarioError> {
    let n = group.count;
    Ok(match group.placement {
        Placement::Circle { center, radius } => (0..n)
            .map(|k| {
                let a = std::f32::consts::TAU * k as f32 / n as f32;
                center + radius * Vec2::new(a.cos(), a.sin())
            })
            .collect(),
        Placement::Rectangle { min, max } => {
            let size = max - min;
            let cols = ((n as f32 * size.x / size.y.max(1e-3)).sqrt().ceil() as usize).max(1);
            let rows = n.div_ceil(cols);
            (0..n)
                .map(|k| {
                    let (c, r) = (k % cols, k / cols);
                    min + size
                        * Vec2::new(
                            (c as f32 + 0.5) / cols as f32,
                            (r as f32 + 0.5) / rows as f32,
                        )
                })
                .collect()
        }
        Placement::Hexagonal { min, max } => {
            let size = max - min;
            let density = n as f32 / (size.x * size.y);
            // The hexagonal packing's spacing at this density, and its rows' height.
            let spacing = (2.0 / (3f32.sqrt() * density)).sqrt();
            let rows = ((size.y / (spacing * 3f32.sqrt() / 2.0)).round() as usize).clamp(1, n);
            let cols = n.div_ceil(rows);
            (0..n)
                .map(|k| {
                    let (c, r) = (k % cols, k / cols);
                    let shift = if r % 2 == 1 { 0.5 } else { 0.0 };
                    min + size
                        * Vec2::new(
                            (c as f32 + 0.25 + shift) / cols as f32,
                            (r as f32 + 0.5) / rows as f32,
                        )
                })
                .collect()
        }
        Placement::Rings { center, spacing } => {
            let mut out = vec![center];
            let mut ring = 1;
            while out.len() < n {
                let r = ring as f32 * spacing;
                let count = (std::f32::consts::TAU * ring as f32).floor() as usize;
                for k in 0..count.min(n - out.len()) {
                    let a = std::f32::consts::TAU * k as f32 / count as f32;
                    out.push(center + r * Vec2::new(a.cos(), a.sin()));
                }
                ring += 1;
            }
            out.truncate(n);
            out
        }
        Placement::Random { min, max } => {
            // Accepted points in cells one gap wide: a candidate is checked against the 3 x 3
            // cells about it, not against every point placed.
            let gap = 2.0 * group.radius + 0.05;
            let mut cells: std::collections::HashMap<(i64, i64), Vec<Vec2>> =
                std::collections::HashMap::new();
            let cell_of = |p: Vec2| ((p.x / gap).floor() as i64, (p.y / gap).floor() as i64);
            let mut out: Vec<Vec2> = Vec::with_capacity(n);
            let mut tries = 0;
            while out.len() < n {
                tries += 1;
                if tries > 200 * n + 1000 {
                    return Err(ScenarioError::NoRoom {
                        group: gi + 1,
                        count: n,
                    });
                }
                let p = min + (max - min) * Vec2::new(rng.unit(), rng.unit());
                let (cx, cz) = cell_of(p);
                let crowded = (-1..=1).any(|dx| {
                    (-1..=1).any(|dz| {
                        cells
                            .get(&(cx + dx, cz + dz))
                            .is_some_and(|c| c.iter().any(|q| (*q - p).length() < gap))
                    })
                });
                if crowded || obstacles.blocks(p, group.radius + 0.05) {
                    continue;
                }
                cells.entry((cx, cz)).or_default().push(p);
                out.push(p);
            }
            out
        }
    })
}

pub(super) fn first_goal(
    group: &Group,
    start: Vec2,
    obstacles: &Obstacles,
    draws: &mut Draws,
) -> Vec2 {
    match &group.goals {
        Goals::Antipode { center } => 2.0 * *center - start,
        Goals::Point(p) => *p,
        Goals::Shift(by) => start + *by,
        Goals::Heading(direction) => start + *direction * HEADING_AHEAD,
        Goals::Waypoints(points) => points[0].aim(start, group.radius),
        Goals::Wander { min, max, .. } => random_point(*min, *max, group.radius, obstacles, draws),
    }
}

pub(super) fn random_point(
    min: Vec2,
    max: Vec2,
    radius: f32,
    obstacles: &Obstacles,
    draws: &mut Draws,
) -> Vec2 {
    for _ in 0..64 {
        let p = min + (max - min) * Vec2::new(draws.unit(), draws.unit());
        if !obstacles.blocks(p, radius + 0.1) {
            return p;
        }
    }
    (min + max) / 2.0
}

impl Simulation {
    pub(super) fn check_overlaps(&mut self) -> Result<(), ScenarioError> {
        let cell = self.avoidance.neighbor_dist.max(2.0 * self.max_radius());
        self.grid.build(&self.positions, cell);
        for i in 0..self.positions.len() {
            let nearest = &mut self.scratch.neighbours;
            self.grid.nearest(&self.positions, i, 1, cell, nearest);
            if let Some(&(d, j)) = nearest.first() {
                let limit = self.radii[i] + self.radii[j as usize];
                if d.sqrt() < limit - 0.01 {
                    let (a, b) = (i.min(j as usize), i.max(j as usize));
                    let within = |k: usize| {
                        let g = self.group_of[k];
                        (
                            g + 1,
                            k - self.group_of.iter().position(|&x| x == g).unwrap_or(0) + 1,
                        )
                    };
                    let ((first_group, first), (second_group, second)) = (within(a), within(b));
                    return Err(ScenarioError::Overlapping {
                        first_group,
                        first,
                        second_group,
                        second,
                        distance: d.sqrt(),
                        radius: self.radii[i],
                    });
                }
            }
        }
        Ok(())
    }
}
