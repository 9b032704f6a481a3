// The simulation step on the GPU around ORCA's passes (sim::scenario::Simulation on the CPU,
// in the same order): `prefer` (preferred velocities), then orca.wgsl's grid and `velocities`,
// `advance` (point agents take the new velocity at once; with bodies, `lead_bodies`, the
// walking crowd's step, `follow_bodies`), up to three contact passes (each the grid with the
// contact cell and `contacts`; `gate` lets the next pass and this one's `apply` run only if
// someone was pushed), `place_bodies` with bodies, and `goals` (arrivals, new goals, the
// stuck rule, the metrics). Every pass leaves its results in buffers that stay on the GPU.
// Once every agent has arrived, later steps change nothing (`finished`), as the CPU stops.

// include: motion_state.wgsl
// include: sim_state.wgsl

// sim::scenario (tests/layout.rs compares them).
const SIDESTEP_AFTER: f32 = 3.0;
const SIDESTEP_FOR: f32 = 1.0;
const SIDESTEP_PROBE: f32 = 1.0;
const SLOW: f32 = 0.1;
const WAYPOINT_REACH: f32 = 1.0;
const PERTURBATION: f32 = 1e-4;
const HEADING_AHEAD: f32 = 100.0;
// sim::orca.
const CLEARANCE_SLACK: f32 = 1e-3;
const TAU: f32 = 6.2831855;

fn unit_of(h: u32) -> f32 {
    return f32(h >> 8u) / 16777216.0;
}

// The perturbation's angle and size (sim::scenario::perturbation).
fn perturbation(i: u32, step: u32) -> vec2<f32> {
    let angle = mix((i * 0x9E3779B9u) ^ (step * 0x85EBCA6Bu));
    let size = mix(angle);
    return vec2<f32>(unit_of(angle) * TAU, unit_of(size) * PERTURBATION);
}

// Draws::unit on the agent's progress.
fn draw(p: ptr<function, GpuProgress>) -> f32 {
    let h = mix((*p).key ^ ((*p).draws * 0x85EBCA6Bu));
    (*p).draws += 1u;
    return unit_of(h);
}

// Whether every agent had arrived before this step.
fn finished() -> bool {
    let at = atomicLoad(&status.finished_step);
    return at != 0u && at <= params.step;
}

// Vec2::clamp_length_max.
fn clamp_length_max(v: vec2<f32>, max: f32) -> vec2<f32> {
    let length_sq = dot(v, v);
    if length_sq > max * max {
        return max * (v / sqrt(length_sq));
    }
    return v;
}

// Vec2::rotate by (cos, sin).
fn rotate_2d(v: vec2<f32>, c: f32, s: f32) -> vec2<f32> {
    return vec2<f32>(v.x * c - v.y * s, v.y * c + v.x * s);
}

@compute @workgroup_size(64)
fn prefer(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= params.agent_count || finished() {
        return;
    }
    let p = progress.data[i];
    var v = vec2<f32>(0.0);
    if !(params.time < p.standing_until || (p.flags & DONE) != 0u) {
        v = clamp_length_max(p.goal - agents.data[i].position, p.speed);
    }
    if p.is_steered != 0u {
        v = p.steered;
    } else if params.time < p.sidestep_until {
        // To the side chosen when it began (sidestep_side).
        v = rotate_2d(v, params.sidestep_cos, p.sidestep_side * params.sidestep_sin);
    }
    let wobble = perturbation(i, params.step);
    agents.data[i].preferred = v + vec2<f32>(cos(wobble.x), sin(wobble.x)) * wobble.y;
}

@compute @workgroup_size(64)
fn advance(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= params.agent_count || finished() {
        return;
    }
    let v = new_velocities.data[i];
    progress.data[i].last = agents.data[i].position;
    agents.data[i].velocity = v;
    agents.data[i].position += v * params.dt;
}

// With bodies, instead of `advance`: ORCA's velocity becomes the body's desired velocity (the
// walking crowd's `step` follows it), and the step starts from where the agent is.
@compute @workgroup_size(64)
fn lead_bodies(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= params.agent_count {
        return;
    }
    // Arrived, the bodies come to a stop.
    if finished() {
        body_desired.data[i] = vec2<f32>(0.0);
        return;
    }
    progress.data[i].last = agents.data[i].position;
    body_desired.data[i] = new_velocities.data[i];
}

// After the walking crowd's `step`: the agent is where its body is, moving as it does.
@compute @workgroup_size(64)
fn follow_bodies(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= params.agent_count || finished() {
        return;
    }
    let s = bodies.data[i];
    agents.data[i].position = s.position;
    agents.data[i].velocity = vec2<f32>(sin(s.heading), cos(s.heading)) * s.speed;
}

// After the contact passes: the body is where they left the agent.
@compute @workgroup_size(64)
fn place_bodies(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= params.agent_count || finished() {
        return;
    }
    bodies.data[i].position = agents.data[i].position;
}

// Obstacles::push_out, over the edges in the cells within `radius`.
fn push_out(p: vec2<f32>, radius: f32) -> vec2<f32> {
    var out = vec2<f32>(0.0);
    walk_edges(p - vec2<f32>(radius), p + vec2<f32>(radius));
    for (var e = walk_next(); e >= 0; e = walk_next()) {
        let k = u32(e);
        let a = vertices.data[k].point;
        let b = vertices.data[vertices.data[k].next].point;
        let r = clamp(dot(p - a, b - a) / dot(b - a, b - a), 0.0, 1.0);
        let nearest = a + r * (b - a);
        let d = length(p - nearest);
        if d < radius && d > 0.0 {
            out += (p - nearest) / d * (radius - d);
        }
    }
    return out;
}

// One Jacobi contact pass (Simulation::resolve_contacts), on the grid built with the contact
// cell: each agent's push away from those it overlaps, averaged, and out of obstacles.
@compute @workgroup_size(64)
fn contacts(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= params.agent_count || finished() {
        return;
    }
    let p = agents.data[i].position;
    let radius = agents.data[i].radius;
    let range_sq = params.cell * params.cell;
    var correction = vec2<f32>(0.0);
    var touching = 0u;
    var collisions = 0u;
    var deepest = 0.0;
    let cells = around(p);
    for (var s = 0u; s < cells.count; s++) {
        let b = cells.buckets[s];
        let end = atomicLoad(&starts.data[b + 1u]);
        for (var at = atomicLoad(&starts.data[b]); at < end; at++) {
            let j = order.data[at];
            let to = way(p, agents.data[j].position);
            let d = dot(to, to);
            if d >= range_sq || j == i {
                continue;
            }
            let overlap = radius + agents.data[j].radius - sqrt(d);
            if overlap > 0.0 && d > 0.0 {
                let away = -to / sqrt(d);
                correction += away * (0.5 * overlap);
                touching += 1u;
                if j > i {
                    collisions += u32(overlap > 0.01);
                    deepest = max(deepest, overlap);
                }
            }
        }
    }
    if touching > 1u {
        correction /= f32(touching);
    }
    let out = push_out(p, radius);
    let push = correction + out;
    contact.data[i] = GpuContact(push, collisions, deepest, u32(length(out) > 0.01), 0u);
    if any(push != vec2<f32>(0.0)) {
        atomicOr(&status.pushed, 1u);
    }
}

// Between contact passes, one thread: the next pass (and the push of this one) runs only if
// this one pushed someone, as the CPU stops at the first pass that pushes nobody.
@compute @workgroup_size(1)
fn gate() {
    var groups = 0u;
    if atomicExchange(&status.pushed, 0u) != 0u {
        groups = 1u;
    }
    // Workgroups of 64 (layout::simulation::WORKGROUP_SIZE).
    let agent_groups = (params.agent_count + 63u) / 64u;
    let table_groups = (params.table_mask + 2u + 63u) / 64u;
    dispatches.agents = DispatchArgs(groups * agent_groups, 1u, 1u);
    dispatches.table = DispatchArgs(groups * table_groups, 1u, 1u);
    dispatches.one = DispatchArgs(groups, 1u, 1u);
}

@compute @workgroup_size(64)
fn apply(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= params.agent_count || finished() {
        return;
    }
    agents.data[i].position += contact.data[i].push;
}

// Obstacles::blocks: within `margin` of an edge, or inside a polygon (the ray from `p` to +x
// crosses its edges an odd number of times).
fn blocks(p: vec2<f32>, margin: f32) -> bool {
    walk_edges(p - vec2<f32>(margin), p + vec2<f32>(margin));
    for (var e = walk_next(); e >= 0; e = walk_next()) {
        let v = vertices.data[u32(e)];
        if dist_sq_point_segment(v.point, vertices.data[v.next].point, p) < margin * margin {
            return true;
        }
    }
    var inside = false;
    walk_edges(p, vec2<f32>(FAR, p.y));
    for (var e = walk_next(); e >= 0; e = walk_next()) {
        let v = vertices.data[u32(e)];
        let a = v.point;
        let b = vertices.data[v.next].point;
        // A two-point wall has no inside: its one vertex's next is its previous.
        if v.next != v.prev {
            if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
                inside = !inside;
            }
        }
    }
    return inside;
}

// Obstacles::sees: whether the segment from a to b crosses no obstacle edge.
fn sees(a: vec2<f32>, b: vec2<f32>) -> bool {
    return clear_way(a, b, 0.0);
}

// Obstacles::clear_way: whether a disc of `radius` can go straight from a to b (the segment
// crosses no edge, and comes no nearer than `radius` to one it is nearer to between its ends
// than at both), over the cells within `radius` of points along it at most a cell apart
// (EdgeGrid::along; an edge seen twice answers the same).
fn clear_way(a: vec2<f32>, b: vec2<f32>, radius: f32) -> bool {
    let samples = u32(min(ceil(length(b - a) / params.grid_cell), 1e6)) + 1u;
    let half = vec2<f32>(params.grid_cell + max(radius, 0.0));
    for (var k = 0u; k <= samples; k++) {
        let at = a + (b - a) * (f32(k) / f32(samples));
        walk_edges(at - half, at + half);
        for (var e = walk_next(); e >= 0; e = walk_next()) {
            let c = vertices.data[u32(e)].point;
            let d = vertices.data[vertices.data[u32(e)].next].point;
            if left_of(c, d, a) * left_of(c, d, b) < 0.0 && left_of(a, b, c) * left_of(a, b, d) < 0.0 {
                return false;
            }
            let ends = min(dist_sq_point_segment(c, d, a), dist_sq_point_segment(c, d, b));
            let between = min(dist_sq_point_segment(a, b, c), dist_sq_point_segment(a, b, d));
            if between < radius * radius && sqrt(between) < sqrt(ends) - CLEARANCE_SLACK {
                return false;
            }
        }
    }
    return true;
}

// random_point in sim::scenario.
fn random_point(lo: vec2<f32>, hi: vec2<f32>, radius: f32, p: ptr<function, GpuProgress>) -> vec2<f32> {
    for (var k = 0; k < 64; k++) {
        let x = draw(p);
        let y = draw(p);
        let q = lo + (hi - lo) * vec2<f32>(x, y);
        if !blocks(q, radius + 0.1) {
            return q;
        }
    }
    return (lo + hi) / 2.0;
}

// Whether an obstacle lies within SIDESTEP_PROBE along `along` from `position`, at points a
// quarter of it apart.
fn way_blocked(position: vec2<f32>, along: vec2<f32>, radius: f32) -> bool {
    for (var k = 1; k <= 4; k++) {
        if blocks(position + along * (SIDESTEP_PROBE * f32(k) / 4.0), radius) {
            return true;
        }
    }
    return false;
}

// sim::scenario::sidestep_side: even agents right, odd left, unless an obstacle lies within
// a metre along that way and not along the other.
fn sidestep_side(i: u32, position: vec2<f32>, goal: vec2<f32>, radius: f32) -> f32 {
    var side = 1.0;
    if i % 2u == 0u {
        side = -1.0;
    }
    let to = goal - position;
    var way = vec2<f32>(0.0);
    if dot(to, to) > 0.0 {
        way = normalize(to);
    }
    let this_way = rotate_2d(way, params.sidestep_cos, side * params.sidestep_sin);
    let other_way = rotate_2d(way, params.sidestep_cos, -side * params.sidestep_sin);
    if way_blocked(position, this_way, radius) && !way_blocked(position, other_way, radius) {
        return -side;
    }
    return side;
}

// Waypoint::aim of waypoint `k` (its middle and the way to one end, two entries of
// `waypoints`): the portal's point nearest `position`, `radius` inside its ends.
fn aim(k: u32, position: vec2<f32>, radius: f32) -> vec2<f32> {
    let at = waypoints.data[2u * k];
    let across = waypoints.data[2u * k + 1u];
    let half = length(across);
    if half <= radius {
        return at;
    }
    let along = across / half;
    let reach = half - radius;
    return at + along * clamp(dot(position - at, along), -reach, reach);
}

// Simulation::update_goals, after the step's time has been added.
@compute @workgroup_size(64)
fn goals(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= params.agent_count || finished() {
        return;
    }
    var position = agents.data[i].position;
    let radius = agents.data[i].radius;
    var p = progress.data[i];
    // The step's contacts, as the last contact pass that ran measured them.
    let measured = contact.data[i];
    p.collisions += measured.collisions;
    p.deepest = max(p.deepest, measured.deepest);
    p.obstacle_hits += measured.in_obstacle;
    p.leg_path += length(position - p.last);
    p.leg_time += params.dt;
    // Out of one end of a periodic corridor, into the other.
    if params.period_length > 0.0 {
        position.x = wrap_x(position.x);
        agents.data[i].position = position;
    }
    let group = groups.data[p.group];
    if group.kind == HEADING {
        p.goal = position + group.min * HEADING_AHEAD;
    }
    // Pushed back behind a wall after passing a waypoint, it heads for that waypoint again;
    // a portal's nearest point moves as the agent does.
    if group.kind == WAYPOINTS {
        if p.waypoint > 0u && !sees(position, p.goal) {
            p.waypoint -= 1u;
        }
        p.goal = aim(group.first + p.waypoint, position, radius);
    }
    let last = group.kind == FINAL_GOAL || (group.kind == WAYPOINTS && p.waypoint + 1u == group.count);
    var arrive = max(WAYPOINT_REACH, radius);
    if last {
        arrive = max(p.arrive, radius);
    }
    // A waypoint on the way is passed once the next is in sight (looked for only within
    // reach).
    var near = length(p.goal - position) <= arrive;
    if near && group.kind == WAYPOINTS && !last {
        near = clear_way(position, aim(group.first + p.waypoint + 1u, position, radius), radius);
    }
    if near && (p.flags & DONE) == 0u && params.time >= p.standing_until {
        // A leg is complete; the straight line ends where the goal is reached, short of it.
        let straight = length(p.goal - p.leg_start) - arrive;
        if straight > 2.0 * radius {
            p.legs += 1u;
            p.time_ratio_sum += p.leg_time / (straight / p.speed);
            p.path_ratio_sum += p.leg_path / straight;
        }
        p.flags |= REACHED_ANY;
        if group.kind == WAYPOINTS && p.waypoint + 1u < group.count {
            p.waypoint += 1u;
            p.goal = aim(group.first + p.waypoint, position, radius);
        } else if group.kind == WANDER {
            if draw(&p) < group.stand {
                p.standing_until = params.time + group.pause * (0.5 + draw(&p));
            }
            p.goal = random_point(group.min, group.max, radius, &p);
        } else {
            p.flags |= DONE;
            if atomicAdd(&status.done, 1u) + 1u == params.agent_count {
                atomicStore(&status.finished_step, params.step + 1u);
            }
        }
        p.leg_start = position;
        p.leg_time = 0.0;
        p.leg_path = 0.0;
    }
    // The stuck rule: slow for a while far from the goal, it steps aside.
    let far = length(p.goal - position) > 2.0 * arrive;
    let waiting = params.time < p.standing_until || (p.flags & DONE) != 0u;
    let speed_now = length(agents.data[i].velocity);
    if far && !waiting && speed_now < SLOW * p.speed {
        p.slow_for += params.dt;
        // Each after its own while, so that a stuck crowd does not step aside as one.
        let after = SIDESTEP_AFTER * (1.0 + perturbation(i, 0u).x / TAU);
        if p.slow_for > after {
            p.sidestep_side = sidestep_side(i, position, p.goal, radius);
            p.sidestep_until = params.time + SIDESTEP_FOR;
            p.slow_for = 0.0;
        }
    } else {
        p.slow_for = 0.0;
    }
    if far && !waiting && speed_now < 0.05 {
        p.stuck_for += params.dt;
    } else {
        p.stuck_for = 0.0;
    }
    progress.data[i] = p;
}
