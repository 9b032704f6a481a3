//! Each agent's random numbers (wander goals, standing) and the perturbation of preferred
//! velocities: hashes of the agent, the seed and a count, so that every backend draws the same
//! ones in any order (`mix` is the same in `shaders/include/sim_state.wgsl`).

/// One agent's random numbers (wander goals, standing): the n-th is a hash of the agent's key
/// and n, so that any backend that keeps the count draws the same ones.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Draws {
    pub key: u32,
    pub count: u32,
}

impl Draws {
    pub fn new(seed: u64, agent: usize) -> Draws {
        let high = mix((seed >> 32) as u32 ^ (agent as u32).wrapping_mul(0x9E37_79B9));
        Draws {
            key: mix(seed as u32 ^ high),
            count: 0,
        }
    }

    /// The next number, in [0, 1).
    pub fn unit(&mut self) -> f32 {
        let h = mix(self.key ^ self.count.wrapping_mul(0x85EB_CA6B));
        self.count = self.count.wrapping_add(1);
        unit_of(h)
    }
}

/// A 32-bit integer hash (the "lowbias32" mixer), the same in the compute shader.
pub fn mix(mut h: u32) -> u32 {
    h ^= h >> 16;
    h = h.wrapping_mul(0x7FEB_352D);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846C_A68B);
    h ^ (h >> 16)
}

/// The top 24 bits of a hash as a number in [0, 1).
fn unit_of(h: u32) -> f32 {
    (h >> 8) as f32 / (1u32 << 24) as f32
}

/// The symmetry-breaking perturbation of preferred velocities, m/s (as RVO2's Blocks example).
pub const PERTURBATION: f32 = 1e-4;

/// The perturbation of agent `i`'s preferred velocity at step `step`: an angle and a size up
/// to [`PERTURBATION`], from a hash of both (the same on every backend).
pub fn perturbation(i: usize, step: usize) -> (f32, f32) {
    let angle = mix((i as u32).wrapping_mul(0x9E37_79B9) ^ (step as u32).wrapping_mul(0x85EB_CA6B));
    let size = mix(angle);
    (
        unit_of(angle) * std::f32::consts::TAU,
        unit_of(size) * PERTURBATION,
    )
}
