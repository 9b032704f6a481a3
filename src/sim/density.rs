//! How fast people walk in a crowd: the density ahead of an agent (its neighbours in the half
//! disc in front of it, over the part of that half disc it can see past the obstacles) limits
//! its preferred speed through Weidmann's fundamental diagram, as the DenseSense filters do
//! for ORCA (Best et al. 2014). The density is taken ahead, not all round: people slow for
//! the crowd in front of them, and speed up in a doorway once the room beyond opens; and of
//! those walking their way or standing, not of those coming against them, whom they pass
//! (counted, two blocks meeting head on slowed each other to a stop before either could step
//! aside: at 1 per m^2 each, 0.26-0.38 m/s; not counted, 0.49).

use glam::Vec2;

use crate::sim::obstacles::left_of;
use crate::sim::scenario::ONCOMING;

/// The radius of the half disc ahead that the density is counted in, metres; smaller where
/// the K nearest neighbours are all nearer (a dense crowd).
pub const AHEAD_RADIUS: f32 = 1.5;
/// Weidmann (1993): v(rho) = v0 (1 - exp(-GAMMA (1/rho - 1/JAM))), per square metre.
pub const WEIDMANN_GAMMA: f32 = 1.913;
pub const JAM_DENSITY: f32 = 5.4;
/// Preferred speeds below this (m/s) have no direction to look ahead along: standing agents.
pub const MOVING: f32 = 0.01;
/// The visible share of the half disc is taken as at least this, so that an agent facing a
/// wall at arm's length does not divide by almost nothing.
pub const MIN_VISIBLE: f32 = 0.25;

/// Sample points of the half disc ahead, in its radius and (forward, left) axes: rings and
/// rays of equal area, so that the share of them seen is the share of the area seen.
pub const SAMPLE_RINGS: usize = 3;
pub const SAMPLE_RAYS: usize = 6;

/// Weidmann's walking speed at `density` per square metre, as a fraction of the free speed.
pub fn weidmann(density: f32) -> f32 {
    if density <= 0.0 {
        return 1.0;
    }
    (1.0 - (-WEIDMANN_GAMMA * (1.0 / density - 1.0 / JAM_DENSITY)).exp()).clamp(0.0, 1.0)
}

/// The sample point `k` of the half disc ahead of radius 1, as (forward, left).
pub fn sample(k: usize) -> Vec2 {
    let (ring, ray) = (k / SAMPLE_RAYS, k % SAMPLE_RAYS);
    let r = ((ring as f32 + 0.5) / SAMPLE_RINGS as f32).sqrt();
    let a = std::f32::consts::PI * ((ray as f32 + 0.5) / SAMPLE_RAYS as f32 - 0.5);
    Vec2::new(r * a.cos(), r * a.sin())
}

/// Every [`sample`], made once.
static SAMPLES: std::sync::LazyLock<[Vec2; SAMPLE_RINGS * SAMPLE_RAYS]> =
    std::sync::LazyLock::new(|| std::array::from_fn(sample));

/// Whether the segment from `a` to `b` crosses the edge from `c` to `d` (Obstacles::sees).
fn crosses(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    left_of(c, d, a) * left_of(c, d, b) < 0.0 && left_of(a, b, c) * left_of(a, b, d) < 0.0
}

/// Agents per square metre in the half disc ahead of an agent at `position` walking along
/// `forward` (a unit vector): its `neighbours` (squared distance, position and velocity,
/// nearest first; `full` when they are the K nearest and farther ones were left out, so that
/// the half disc ends at the farthest) that lie ahead and in sight and do not come against it
/// faster than [`ONCOMING`], over the area of the half disc in sight past the `edges` it
/// faces.
pub fn density_ahead(
    position: Vec2,
    forward: Vec2,
    neighbours: impl Iterator<Item = (f32, Vec2, Vec2)> + Clone,
    full: bool,
    range: f32,
    edges: &[(Vec2, Vec2)],
) -> f32 {
    let reach = AHEAD_RADIUS.min(range);
    let mut radius_sq = reach * reach;
    if full {
        if let Some((d, _, _)) = neighbours.clone().last() {
            radius_sq = radius_sq.min(d);
        }
    }
    if radius_sq <= 0.0 {
        return 0.0;
    }
    let radius = radius_sq.sqrt();
    let seen = |q: Vec2| edges.iter().all(|&(c, d)| !crosses(position, q, c, d));
    let left = forward.perp();
    // With no edge in range every sample is in sight.
    let visible = if edges.is_empty() {
        SAMPLES.len()
    } else {
        SAMPLES
            .iter()
            .filter(|s| seen(position + forward * (s.x * radius) + left * (s.y * radius)))
            .count()
    };
    let share = (visible as f32 / SAMPLES.len() as f32).max(MIN_VISIBLE);
    let mut count = 0;
    for (d, q, v) in neighbours {
        // The farthest of a full list on the rim counts: in a packed crowd the next ring of
        // neighbours lies at the same distance, and leaving it out would halve the density.
        let ahead = (q - position).dot(forward) > 0.0;
        if d <= radius_sq && ahead && v.dot(forward) >= -ONCOMING && seen(q) {
            count += 1;
        }
    }
    count as f32 / (share * 0.5 * std::f32::consts::PI * radius * radius)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weidmann_gives_the_published_capacity() {
        // 1.34 m/s free; the flow per metre peaks at 1.22 1/(m s) near 1.75 /m^2.
        let flow = |rho: f32| rho * 1.34 * weidmann(rho);
        let (peak_at, peak) = (1..500)
            .map(|k| k as f32 * 0.01)
            .map(|rho| (rho, flow(rho)))
            .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        assert!((peak - 1.22).abs() < 0.01, "{peak}");
        assert!((peak_at - 1.75).abs() < 0.1, "{peak_at}");
        assert!((1.34 * weidmann(1.0) - 1.06).abs() < 0.01);
        assert_eq!(weidmann(0.0), 1.0);
        assert_eq!(weidmann(JAM_DENSITY + 1.0), 0.0);
    }

    #[test]
    fn samples_cover_the_half_disc_ahead_evenly() {
        let n = SAMPLE_RINGS * SAMPLE_RAYS;
        let points: Vec<Vec2> = (0..n).map(sample).collect();
        assert!(points.iter().all(|p| p.x > 0.0 && p.length() < 1.0));
        // As many on the left as on the right, as many inside radius sqrt(1/2) as outside.
        assert_eq!(points.iter().filter(|p| p.y > 0.0).count(), n / 2);
        let inner = points.iter().filter(|p| p.length() < 0.5f32.sqrt()).count();
        assert!((inner as i32 - (n / 2) as i32).abs() <= SAMPLE_RAYS as i32 / 2);
    }

    #[test]
    fn counts_only_those_ahead_and_in_sight() {
        let at = Vec2::ZERO;
        let forward = Vec2::X;
        let ahead = (0.25, Vec2::new(0.5, 0.0), Vec2::ZERO);
        let behind = (0.25, Vec2::new(-0.5, 0.0), Vec2::ZERO);
        let one = density_ahead(at, forward, [ahead, behind].into_iter(), false, 6.0, &[]);
        let half_disc = 0.5 * std::f32::consts::PI * AHEAD_RADIUS * AHEAD_RADIUS;
        assert!((one - 1.0 / half_disc).abs() < 1e-6, "{one}");
        // One coming against it is passed, not followed; one walking its way slowly counts.
        let coming = (0.25, Vec2::new(0.5, 0.0), Vec2::new(-1.0, 0.0));
        let slow = (0.25, Vec2::new(0.5, 0.1), Vec2::new(0.3, 0.0));
        let both = density_ahead(at, forward, [coming, slow].into_iter(), false, 6.0, &[]);
        assert!((both - 1.0 / half_disc).abs() < 1e-6, "{both}");
        // A wall across the way at 0.3 m hides the one ahead and most of the half disc.
        let wall = [(Vec2::new(0.3, -5.0), Vec2::new(0.3, 5.0))];
        let hidden = density_ahead(at, forward, [ahead].into_iter(), false, 6.0, &wall);
        assert_eq!(hidden, 0.0);
    }

    #[test]
    fn a_wall_beside_the_way_raises_the_density_of_those_in_sight() {
        let forward = Vec2::X;
        let crowd: Vec<(f32, Vec2, Vec2)> = vec![(0.5, Vec2::new(0.5, 0.5), Vec2::ZERO)];
        let open = density_ahead(Vec2::ZERO, forward, crowd.iter().copied(), false, 6.0, &[]);
        // A wall along the way 0.8 m to the right hides the samples beyond it.
        let wall = [(Vec2::new(-5.0, -0.8), Vec2::new(5.0, -0.8))];
        let walled = density_ahead(
            Vec2::ZERO,
            forward,
            crowd.iter().copied(),
            false,
            6.0,
            &wall,
        );
        // The segment beyond it is 18% of the half disc: 1.22 times the density in sight.
        let ratio = walled / open;
        assert!((1.1..1.35).contains(&ratio), "{open} {walled}");
    }

    #[test]
    fn a_full_neighbour_list_shrinks_the_half_disc_to_the_farthest() {
        let forward = Vec2::X;
        let near: Vec<(f32, Vec2, Vec2)> = (0..4)
            .map(|k| {
                let q = Vec2::new(0.3 + 0.1 * k as f32, 0.0);
                (q.length_squared(), q, Vec2::ZERO)
            })
            .collect();
        let open = density_ahead(Vec2::ZERO, forward, near.iter().copied(), false, 6.0, &[]);
        let full = density_ahead(Vec2::ZERO, forward, near.iter().copied(), true, 6.0, &[]);
        // Full, the radius is the farthest's 0.6 m, and it counts: four.
        let expected = 4.0 / (0.5 * std::f32::consts::PI * 0.36);
        assert!((full - expected).abs() < 1e-3 * expected, "{full}");
        assert!(full > open);
    }
}
