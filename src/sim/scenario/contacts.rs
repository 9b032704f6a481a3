//! The contact passes: Jacobi passes that push overlapping agents apart and out of the
//! obstacles, and count the collisions (`contacts`, `gate` and `apply` in `shaders/step.wgsl`).

use glam::Vec2;
use rayon::prelude::*;

use crate::sim::neighbors::offset;

use super::step::PARALLEL_AGENTS;
use super::Simulation;

/// What a contact pass measured of one agent.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Contact {
    collisions: u32,
    deepest: f32,
    in_obstacle: bool,
}

/// Jacobi passes of contact resolution per step.
pub const CONTACT_PASSES: usize = 2;

impl Simulation {
    /// The reach of the contact passes: twice the largest radius.
    pub fn contact_reach(&self) -> f32 {
        (2.0 * self.max_radius()).max(1e-3)
    }

    /// Where agents overlap after a step (ORCA's linear program had no room, or the 3-D
    /// fallback let some constraint go), they push each other apart, each by half the
    /// overlap averaged over its contacts, and out of obstacles: up to [`CONTACT_PASSES`]
    /// Jacobi passes (every correction from the same positions, then all applied), the same on
    /// every backend. The pass that finds nothing to push (or the one after the last push)
    /// measures the step.
    pub(super) fn resolve_contacts(&mut self) {
        let n = self.len();
        let reach = self.contact_reach();
        self.push.resize(n, Vec2::ZERO);
        self.contact.resize(n, Contact::default());
        for pass in 0..=CONTACT_PASSES {
            self.grid.build(&self.positions, reach);
            let (mut push, mut contact) = (
                std::mem::take(&mut self.push),
                std::mem::take(&mut self.contact),
            );
            let this = &*self;
            let measure = |(i, (correction, contact)): (usize, (&mut Vec2, &mut Contact))| {
                (*correction, *contact) = this.contact_of(i, reach);
            };
            match &self.pool {
                Some(pool) => pool.install(|| {
                    push.par_iter_mut()
                        .zip(contact.par_iter_mut())
                        .enumerate()
                        .with_min_len(PARALLEL_AGENTS)
                        .for_each(measure)
                }),
                None => push
                    .iter_mut()
                    .zip(contact.iter_mut())
                    .enumerate()
                    .for_each(measure),
            }
            (self.push, self.contact) = (push, contact);
            let pushed = self.push.iter().any(|c| *c != Vec2::ZERO);
            if !pushed || pass == CONTACT_PASSES {
                for (p, c) in self.progress.iter_mut().zip(&self.contact) {
                    p.collisions += c.collisions;
                    p.deepest = p.deepest.max(c.deepest);
                    p.obstacle_hits += u32::from(c.in_obstacle);
                }
                return;
            }
            for (p, c) in self.positions.iter_mut().zip(&self.push) {
                *p += *c;
            }
        }
    }

    /// Agent `i`'s push in a contact pass on this pass's grid (of cells `reach`), and what
    /// it measured.
    fn contact_of(&self, i: usize, reach: f32) -> (Vec2, Contact) {
        let (positions, radii, period) = (&self.positions, &self.radii, self.period);
        let mut correction = Vec2::ZERO;
        let mut contact = Contact::default();
        let mut contacts = 0;
        self.grid.within(positions[i], i, reach, |j, d| {
            let overlap = radii[i] + radii[j] - d.sqrt();
            if overlap > 0.0 && d > 0.0 {
                let away = -offset(period, positions[i], positions[j]) / d.sqrt();
                correction += away * (0.5 * overlap);
                contacts += 1;
                if j > i {
                    contact.collisions += u32::from(overlap > 0.01);
                    contact.deepest = contact.deepest.max(overlap);
                }
            }
        });
        if contacts > 1 {
            correction /= contacts as f32;
        }
        let out = self.obstacles.push_out(positions[i], radii[i]);
        contact.in_obstacle = out.length() > 0.01;
        (correction + out, contact)
    }
}
