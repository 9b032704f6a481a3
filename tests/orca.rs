//! ORCA on the CPU (`sim::orca`, `sim::scenario`): head-on agents pass, a lone agent walks the
//! straight line, obstacles are never entered, and RVO2's Circle arrives without collisions.

mod common;

use crowd::sim::scenario::{Avoidance, Goals, Group, Placement, Scenario, Simulation, Waypoint};
use glam::Vec2;

/// RVO2's Circle example: agents 1.5 m in radius on a circle swap to the antipode at 1 m/s
/// (at most 2), looking 10 s ahead at 10 neighbours within 15 m, at 0.25 s steps.
const MARGIN: f32 = 0.1;

fn rvo2_circle(agents: usize) -> Scenario {
    Scenario {
        name: "circle".into(),
        dt: 0.25,
        seconds: 2000.0,
        avoidance: Avoidance {
            neighbor_dist: 15.0,
            max_neighbors: 10,
            time_horizon: 10.0,
            time_horizon_obst: 10.0,
            margin: MARGIN,
            model: crowd::sim::scenario::CrowdModel::Orca,
            keep_right: crowd::sim::scenario::KeepRight::Always,
        },
        groups: vec![Group {
            count: agents,
            // Neighbours 5 m apart along the circle.
            placement: Placement::Circle {
                center: Vec2::ZERO,
                radius: 5.0 * agents as f32 / std::f32::consts::TAU,
            },
            goals: Goals::Antipode { center: Vec2::ZERO },
            speed: 1.0,
            speed_spread: 0.0,
            max_speed_factor: 2.0,
            radius: 1.5,
            arrive: 1.5,
        }],
        obstacles: Vec::new(),
        period: None,
    }
}

fn human(count: usize, placement: Placement, goals: Goals, obstacles: Vec<Vec<Vec2>>) -> Scenario {
    Scenario {
        name: "test".into(),
        dt: 1.0 / 30.0,
        seconds: 60.0,
        avoidance: Avoidance {
            neighbor_dist: 5.0,
            max_neighbors: 10,
            time_horizon: 3.0,
            time_horizon_obst: 2.0,
            margin: 0.03,
            model: crowd::sim::scenario::CrowdModel::Orca,
            keep_right: crowd::sim::scenario::KeepRight::Always,
        },
        groups: vec![Group {
            count,
            placement,
            goals,
            speed: 1.3,
            speed_spread: 0.0,
            max_speed_factor: 1.5,
            radius: 0.3,
            arrive: 0.3,
        }],
        obstacles,
        period: None,
    }
}

fn run(sim: &mut Simulation, seconds: f32) {
    let steps = (seconds / sim.dt()) as usize;
    for _ in 0..steps {
        sim.step();
        if sim.finished() {
            break;
        }
    }
}

#[test]
fn two_agents_head_on_pass_each_other() {
    let scenario = human(
        2,
        Placement::Circle {
            center: Vec2::ZERO,
            radius: 5.0,
        },
        Goals::Antipode { center: Vec2::ZERO },
        Vec::new(),
    );
    let mut sim = Simulation::new(&scenario, 1).unwrap();
    run(&mut sim, 30.0);
    let m = sim.metrics();
    assert_eq!(m.reached, 1.0, "{m:?}");
    assert_eq!(m.collisions_per_agent_step, 0.0, "{m:?}");
    // They swerved round each other, but not far.
    assert!(
        m.path_ratio.unwrap() > 1.0 && m.path_ratio.unwrap() < 1.1,
        "{m:?}"
    );
}

#[test]
fn a_lone_agent_walks_the_straight_line_at_its_preferred_speed() {
    let scenario = human(
        1,
        Placement::Circle {
            center: Vec2::new(5.0, 0.0),
            radius: 5.0,
        },
        Goals::Point(Vec2::new(30.0, 0.0)),
        Vec::new(),
    );
    let mut sim = Simulation::new(&scenario, 1).unwrap();
    run(&mut sim, 40.0);
    let m = sim.metrics();
    assert_eq!(m.reached, 1.0, "{m:?}");
    assert!((m.path_ratio.unwrap() - 1.0).abs() < 1e-3, "{m:?}");
    // 20 m at 1.3 m/s, the last second slowing down onto the goal.
    assert!(m.time_ratio.unwrap() < 1.07, "{m:?}");
}

#[test]
fn agents_never_enter_an_obstacle() {
    // Twenty agents walk at a box between them and their goal, past its corner.
    let block = vec![
        Vec2::new(-2.0, -2.0),
        Vec2::new(2.0, -2.0),
        Vec2::new(2.0, 2.0),
        Vec2::new(-2.0, 2.0),
    ];
    let scenario = human(
        20,
        Placement::Rectangle {
            min: Vec2::new(-4.0, -12.0),
            max: Vec2::new(4.0, -8.0),
        },
        Goals::Point(Vec2::new(3.5, 12.0)),
        vec![block],
    );
    // All make for one point: they have arrived within 2.5 m of it.
    let mut scenario = scenario;
    scenario.groups[0].arrive = 2.5;
    let mut sim = Simulation::new(&scenario, 1).unwrap();
    run(&mut sim, 60.0);
    let m = sim.metrics();
    assert_eq!(m.obstacle_penetrations, 0, "{m:?}");
    assert_eq!(m.reached, 1.0, "{m:?}");
}

#[test]
fn rvo2s_circle_of_1000_arrives_within_the_targets() {
    // RVO2 itself, on this kind of machine: 0.017 collisions per agent step, 0.84 m deep at
    // most, time ratio 1.29, path ratio 1.08.
    let mut sim = Simulation::new(&rvo2_circle(1000), 1).unwrap();
    run(&mut sim, 4000.0);
    let m = sim.metrics();
    println!("{m:?}");
    assert_eq!(m.reached, 1.0, "{m:?}");
    assert_eq!(m.stuck, 0, "{m:?}");
    assert!(m.collisions_per_agent_step <= 0.002, "{m:?}");
    assert!(m.max_penetration_m <= 0.10, "{m:?}");
    assert!(
        m.time_ratio.unwrap() <= 1.29 && m.path_ratio.unwrap() <= 1.08,
        "{m:?}"
    );
}

/// A room's wall with a 1 m door at x = 0, and an agent in the room below the door.
fn door(start: Vec2) -> Scenario {
    let wall = |a: (f32, f32), b: (f32, f32)| vec![Vec2::from(a), Vec2::from(b)];
    human(
        1,
        Placement::Rectangle {
            min: start - 0.01,
            max: start + 0.01,
        },
        Goals::Waypoints(vec![
            Waypoint::point(Vec2::new(0.5, 0.0)),
            Waypoint::point(Vec2::new(8.0, 0.0)),
        ]),
        vec![wall((0.0, -5.0), (0.0, -0.5)), wall((0.0, 0.5), (0.0, 5.0))],
    )
}

#[test]
fn an_agent_pushed_back_behind_the_wall_heads_for_the_door_again() {
    // As if the crowd had pushed it back below the door after it passed: its goal is the
    // point beyond, straight through the wall.
    let mut sim = Simulation::new(&door(Vec2::new(-0.3, -0.9)), 1).unwrap();
    let p = &mut sim.progress_mut()[0];
    p.waypoint = 1;
    p.goal = Vec2::new(8.0, 0.0);
    run(&mut sim, 20.0);
    assert!(sim.finished(), "still at {} after 20 s", sim.positions[0]);
}

#[test]
fn a_door_is_passed_only_once_the_way_beyond_is_in_sight() {
    // Within a metre of the door's waypoint but below the wall's end: the next waypoint lies
    // behind the wall, so the door is still the goal.
    let mut sim = Simulation::new(&door(Vec2::new(-0.31, -0.55)), 1).unwrap();
    sim.step();
    assert_eq!(sim.progress()[0].waypoint, 0);
    run(&mut sim, 20.0);
    assert!(sim.finished(), "still at {} after 20 s", sim.positions[0]);
}

#[test]
fn a_disc_at_a_doors_post_has_no_clear_way_past_it() {
    let mut obstacles = crowd::sim::obstacles::Obstacles::default();
    obstacles.add(&[Vec2::new(0.0, -5.0), Vec2::new(0.0, -0.4)]);
    obstacles.add(&[Vec2::new(0.0, 0.4), Vec2::new(0.0, 5.0)]);
    // Pressed to the wall at the post of a 0.8 m door, its centre sees the far goal through
    // the opening, but its body would cut the post.
    let (post, far) = (Vec2::new(-0.25, -0.39), Vec2::new(30.0, 0.0));
    assert!(obstacles.sees(post, far));
    assert!(!obstacles.clear_way(post, far, 0.25));
    // From the door's middle, and along the wall it is pressed to, the way is clear.
    assert!(obstacles.clear_way(Vec2::new(-0.25, 0.0), far, 0.25));
    assert!(obstacles.clear_way(post, Vec2::new(-0.25, -4.0), 0.25));
}

#[test]
fn people_queueing_for_a_door_take_turns() {
    use crowd::sim::scenario::{goes_first, held_to_its_way, Turn};
    let way = Vec2::X;
    // Further along the route goes first, wherever it stands.
    assert_eq!(goes_first(0, 1, (1, 0), Vec2::X, way, way), Turn::Mine);
    assert_eq!(goes_first(0, 1, (0, 1), -Vec2::X, way, way), Turn::Theirs);
    // At the same waypoint, the one ahead along the way they share.
    let towards = Vec2::new(0.6, 0.8);
    assert_eq!(
        goes_first(0, 1, (0, 0), Vec2::new(0.5, 0.3), way, towards),
        Turn::Theirs
    );
    assert_eq!(
        goes_first(1, 0, (0, 0), Vec2::new(-0.5, -0.3), towards, way),
        Turn::Mine
    );
    // Side by side, exactly: always one of the two, whichever asks.
    for (i, j) in [(0, 1), (2, 7), (40, 3)] {
        let side = Vec2::new(0.0, 0.5);
        let a = goes_first(i, j, (0, 0), side, way, way);
        let b = goes_first(j, i, (0, 0), -side, way, way);
        assert_ne!(a, b, "{i} and {j}");
    }
    // One ahead stepping back counts as standing; stepping aside or on, as it moves.
    let ahead = Vec2::new(0.5, 0.0);
    assert_eq!(
        held_to_its_way(Vec2::new(-0.4, 0.3), ahead, way),
        Vec2::new(0.0, 0.3)
    );
    assert_eq!(
        held_to_its_way(Vec2::new(0.4, 0.3), ahead, way),
        Vec2::new(0.4, 0.3)
    );
    assert_eq!(
        held_to_its_way(Vec2::new(0.4, 0.3), -ahead, way),
        Vec2::new(0.4, 0.3)
    );
}

#[test]
fn an_agent_pinned_against_a_wall_steps_aside_away_from_it() {
    use crowd::sim::scenario::sidestep_side;
    let mut obstacles = crowd::sim::obstacles::Obstacles::default();
    obstacles.add(&[Vec2::new(0.0, -5.0), Vec2::new(0.0, 5.0)]);
    // At x = -0.3 beside the wall at x = 0, going up and to the right through it: the right
    // (an even agent's side) runs into the wall, the left is open; and the mirror image for
    // an odd agent going down and to the right.
    let at = Vec2::new(-0.3, 0.0);
    let (up, down) = (Vec2::new(5.0, 5.0), Vec2::new(5.0, -5.0));
    assert_eq!(sidestep_side(0, at, up, 0.25, &obstacles), 1.0);
    assert_eq!(sidestep_side(1, at, up, 0.25, &obstacles), 1.0);
    assert_eq!(sidestep_side(1, at, down, 0.25, &obstacles), -1.0);
    let goal = up;
    // In the open, even agents go right and odd ones left.
    let open = crowd::sim::obstacles::Obstacles::default();
    assert_eq!(sidestep_side(0, at, goal, 0.25, &open), -1.0);
    assert_eq!(sidestep_side(1, at, goal, 0.25, &open), 1.0);
}

#[test]
fn obstacle_queries_through_the_grid_match_a_scan_of_every_edge() {
    use crowd::sim::obstacles::Obstacles;
    // 200 small squares and a long diagonal wall: more edges than are scanned, so the queries
    // go through the grid; each is checked against the same test over every edge.
    let mut rng = crowd::anim::crowd::SplitMix64(7);
    let mut obstacles = Obstacles::default();
    for _ in 0..200 {
        let c = Vec2::new(rng.unit() * 100.0 - 50.0, rng.unit() * 100.0 - 50.0);
        let s = 0.2 + rng.unit();
        obstacles.add(&[
            c + Vec2::new(-s, -s),
            c + Vec2::new(s, -s),
            c + Vec2::new(s, s),
            c + Vec2::new(-s, s),
        ]);
    }
    obstacles.add(&[Vec2::new(-60.0, -55.0), Vec2::new(55.0, 60.0)]);
    let edges = obstacles.edges();
    let dist_sq = |(a, b): (Vec2, Vec2), p: Vec2| {
        let r = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
        (p - (a + r * (b - a))).length_squared()
    };
    let crosses = |(c, d): (Vec2, Vec2), a: Vec2, b: Vec2| {
        let left = |a: Vec2, b: Vec2, c: Vec2| (a - c).perp_dot(b - a);
        left(c, d, a) * left(c, d, b) < 0.0 && left(a, b, c) * left(a, b, d) < 0.0
    };
    let mut near = Vec::new();
    let (mut blocked, mut hidden, mut narrow) = (0, 0, 0);
    for _ in 0..3000 {
        let p = Vec2::new(rng.unit() * 130.0 - 65.0, rng.unit() * 130.0 - 65.0);
        let q = Vec2::new(rng.unit() * 130.0 - 65.0, rng.unit() * 130.0 - 65.0);
        let range = rng.unit() * 6.0;
        // Every edge within range and facing p is found, nearest first, up to the limit.
        obstacles.near(p, range, &mut near);
        let facing: Vec<usize> = (0..edges.len())
            .filter(|&i| {
                let (a, b) = edges[i];
                (a - p).perp_dot(b - a) < 0.0 && dist_sq(edges[i], p) < range * range
            })
            .collect();
        let found: Vec<usize> = near.iter().map(|&(_, i)| i).collect();
        if facing.len() <= crowd::sim::orca::MAX_EDGES {
            let mut sorted = found.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, facing, "near {p} within {range}");
        }
        assert!(near.windows(2).all(|w| w[0].0 <= w[1].0));
        // Blocked within the margin, or inside a square: the same as over every edge.
        let margin = range / 4.0;
        let close = edges.iter().any(|&e| dist_sq(e, p) < margin * margin);
        let inside = (0..200).any(|k| {
            let square = &edges[4 * k..4 * k + 4];
            let (lo, hi) = (square[0].0, square[2].0);
            p.x > lo.x && p.x < hi.x && p.y > lo.y && p.y < hi.y
        });
        assert_eq!(obstacles.blocks(p, margin), close || inside, "blocks {p}");
        blocked += usize::from(close || inside);
        let clear = !edges.iter().any(|&e| crosses(e, p, q));
        assert_eq!(obstacles.sees(p, q), clear, "sees {p} to {q}");
        hidden += usize::from(!clear);
        // A disc's way: no crossing, and no edge nearer between the ends than at both.
        let radius = rng.unit() * 0.5;
        let segment_dist = |c: Vec2, d: Vec2| dist_sq((p, q), c).min(dist_sq((p, q), d));
        let cut = edges.iter().any(|&(c, d)| {
            let between = segment_dist(c, d);
            let ends = dist_sq((c, d), p).min(dist_sq((c, d), q));
            between < radius * radius && between.sqrt() < ends.sqrt() - 1e-3
        });
        assert_eq!(
            obstacles.clear_way(p, q, radius),
            clear && !cut,
            "clear way {p} to {q}, radius {radius}"
        );
        narrow += usize::from(clear && cut);
    }
    // The cases were not all of one kind.
    assert!(
        blocked > 100 && hidden > 1000 && narrow > 10,
        "{blocked} blocked, {hidden} hidden, {narrow} seen but too narrow"
    );
}

#[test]
fn every_edge_lies_in_the_grid_whatever_its_size() {
    use crowd::sim::edge_grid::EdgeGrid;
    // Edges on the bounds' far sides (x = 40, z = 40) included, at 1, 3 and 1024 cells a side:
    // the cells about a point near an edge list it.
    let mut rng = crowd::anim::crowd::SplitMix64(11);
    let mut edges = vec![
        (Vec2::new(40.0, -40.0), Vec2::new(40.0, 40.0)),
        (Vec2::new(40.0, 40.0), Vec2::new(-40.0, 40.0)),
    ];
    for _ in 0..300 {
        let a = Vec2::new(rng.unit() * 78.0 - 39.0, rng.unit() * 78.0 - 39.0);
        edges.push((a, a + Vec2::new(rng.unit() - 0.5, rng.unit() - 0.5)));
    }
    for side in [1, 3, 1024] {
        let grid = EdgeGrid::with_side(&edges, side);
        assert!(grid.cols <= side && grid.rows <= side);
        let mut found = Vec::new();
        for (e, &(a, b)) in edges.iter().enumerate() {
            for p in [a, b, (a + b) / 2.0] {
                grid.near(p, 0.01, &mut found);
                assert!(
                    found.contains(&(e as u32)),
                    "{side} a side: edge {e} not near {p}"
                );
            }
            let first = grid.firsts[e];
            let (c0, r0) = ((first & 0xFFFF) as usize, (first >> 16) as usize);
            let cell = r0 * grid.cols + c0;
            let listed = &grid.edges[grid.starts[cell] as usize..grid.starts[cell + 1] as usize];
            assert!(
                listed.contains(&(e as u32)),
                "{side} a side: edge {e} not in its first cell"
            );
        }
    }
}

#[test]
fn long_walls_across_a_fine_grid_are_listed_within_a_bound() {
    use crowd::sim::edge_grid::{max_listed, EdgeGrid};
    // 50,000 walls across the 200 km the coordinates allow, beside short ones: at about one
    // cell per edge, each wall would be listed in 50,000 cells (10 GB); the grid coarsens.
    let mut edges = vec![(Vec2::new(-1e5, -1e5), Vec2::new(1e5, 1e5)); 50_000];
    edges.extend((0..50_000).map(|k| {
        let a = Vec2::new(k as f32 - 25_000.0, 0.0);
        (a, a + Vec2::new(0.5, 0.5))
    }));
    let started = std::time::Instant::now();
    let grid = EdgeGrid::build(&edges);
    assert!(
        grid.edges.len() as u64 <= max_listed(edges.len()),
        "{} listed",
        grid.edges.len()
    );
    let mut found = Vec::new();
    grid.near(Vec2::new(10.0, 10.0), 1.0, &mut found);
    assert!(found.contains(&0) && found.contains(&49_999), "{found:?}");
    println!(
        "built in {:?}: {} x {} cells",
        started.elapsed(),
        grid.cols,
        grid.rows
    );
}

#[test]
fn the_step_is_the_same_on_any_number_of_threads() {
    // Obstacles, waypoints and wanderers (the plaza), and pedestrians round a periodic
    // corridor: every position and metric alike, bit for bit, on one thread and on three.
    for (name, agents) in [("plaza", Some(300)), ("periodic", None)] {
        let file = crowd::asset::scenario::load(&common::repo_path(&format!(
            "scenarios/{name}.scenario.xml"
        )))
        .unwrap();
        let scenario = match agents {
            Some(n) => file.scenario.with_agents(n),
            None => file.scenario,
        };
        let mut one = Simulation::new(&scenario, 1).unwrap();
        let mut three = Simulation::new(&scenario, 1).unwrap();
        three.set_threads(3).unwrap();
        assert_eq!(three.threads(), 3);
        for _ in 0..300 {
            one.step();
            three.step();
        }
        assert_eq!(one.positions, three.positions, "{name}");
        assert_eq!(one.velocities, three.velocities, "{name}");
        assert_eq!(one.metrics(), three.metrics(), "{name}");
    }
}
