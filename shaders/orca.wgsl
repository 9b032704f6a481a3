// ORCA's new velocities on the GPU, from the agents' positions, velocities and preferred
// velocities (sim::scenario::Simulation::new_velocities, sim::orca and sim::neighbors on the
// CPU): the hashed grid by counting sort (`clear`, `count`, `scan`, `scatter`), then per agent
// its K nearest neighbours, the obstacle edges facing it, their half-planes, and the linear
// programs (`velocities`). The arithmetic follows the CPU reference line for line. The grid
// passes also serve the contact passes of step.wgsl, with their own cell.

// include: motion_state.wgsl
// include: sim_state.wgsl

const EPSILON: f32 = 1e-5;
// Array sizes (MAX_NEIGHBORS and MAX_EDGES in src/sim/orca.rs; a line for each neighbour and
// edge).
const MAX_NEIGHBORS: u32 = 32u;
const MAX_EDGES: u32 = 32u;
const MAX_LINES: u32 = 64u;
const SCAN_THREADS: u32 = 256u;
const PI: f32 = 3.1415927;
// sim::density.
const AHEAD_RADIUS: f32 = 1.5;
const WEIDMANN_GAMMA: f32 = 1.913;
const JAM_DENSITY: f32 = 5.4;
const MOVING: f32 = 0.01;
const MIN_VISIBLE: f32 = 0.25;
// sim::scenario.
const PERSONAL_SPACE_GIVE: f32 = 0.03;
const TOGETHER: f32 = 1.0;
const ONCOMING: f32 = 0.1;
const QUEUE_TIE: f32 = 0.03;
const SAMPLE_RINGS: u32 = 3u;
const SAMPLE_RAYS: u32 = 6u;

@compute @workgroup_size(64)
fn clear(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x <= params.table_mask + 1u {
        atomicStore(&starts.data[id.x], 0u);
        if id.x <= params.table_mask {
            atomicStore(&fill.data[id.x], 0u);
        }
    }
}

@compute @workgroup_size(64)
fn count(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x < params.agent_count {
        let b = bucket_of(cell_of(agents.data[id.x].position));
        atomicAdd(&starts.data[b + 1u], 1u);
    }
}

var<workgroup> partial: array<u32, SCAN_THREADS>;

// An inclusive prefix sum over starts[1..=buckets] in one workgroup: each thread sums its
// chunk, the chunk sums are scanned, then each chunk is written.
@compute @workgroup_size(256)
fn scan(@builtin(local_invocation_index) lane: u32) {
    let total = params.table_mask + 1u;
    let chunk = (total + SCAN_THREADS - 1u) / SCAN_THREADS;
    let first = 1u + lane * chunk;
    var sum = 0u;
    for (var k = 0u; k < chunk; k++) {
        let i = first + k;
        if i <= total {
            sum += atomicLoad(&starts.data[i]);
        }
    }
    partial[lane] = sum;
    workgroupBarrier();
    if lane == 0u {
        var running = 0u;
        for (var t = 0u; t < SCAN_THREADS; t++) {
            let v = partial[t];
            partial[t] = running;
            running += v;
        }
    }
    workgroupBarrier();
    var running = partial[lane];
    for (var k = 0u; k < chunk; k++) {
        let i = first + k;
        if i <= total {
            running += atomicLoad(&starts.data[i]);
            atomicStore(&starts.data[i], running);
        }
    }
}

@compute @workgroup_size(64)
fn scatter(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x < params.agent_count {
        let b = bucket_of(cell_of(agents.data[id.x].position));
        let at = atomicLoad(&starts.data[b]) + atomicAdd(&fill.data[b], 1u);
        order.data[at] = id.x;
    }
}

struct Line {
    point: vec2<f32>,
    direction: vec2<f32>,
}

// The agent's neighbours, nearest first (squared distance, agent), and its obstacle edges.
var<private> near_d: array<f32, MAX_NEIGHBORS>;
var<private> near_j: array<u32, MAX_NEIGHBORS>;
var<private> near_count: u32;
var<private> edge_d: array<f32, MAX_EDGES>;
var<private> edge_v: array<u32, MAX_EDGES>;
var<private> edge_count: u32;
var<private> lines: array<Line, MAX_LINES>;
var<private> line_count: u32;
var<private> projected: array<Line, MAX_LINES>;
var<private> projected_count: u32;

// Whether (d, j) comes before (e, k): by distance, then by agent.
fn before(d: f32, j: u32, e: f32, k: u32) -> bool {
    return d < e || (d == e && j < k);
}

// Offers (d, j) to a list of `count` entries nearest first (`before`), kept to `cap`; the
// new count. For the K nearest agents and the nearest obstacle edges alike (MAX_NEIGHBORS
// and MAX_EDGES are equal).
fn offer_nearest(
    ds: ptr<private, array<f32, MAX_NEIGHBORS>>,
    js: ptr<private, array<u32, MAX_NEIGHBORS>>,
    count: u32,
    cap: u32,
    d: f32,
    j: u32,
) -> u32 {
    var place = count;
    while place > 0u && before(d, j, (*ds)[place - 1u], (*js)[place - 1u]) {
        place -= 1u;
    }
    if place >= cap {
        return count;
    }
    var last = min(count, cap - 1u);
    while last > place {
        (*ds)[last] = (*ds)[last - 1u];
        (*js)[last] = (*js)[last - 1u];
        last -= 1u;
    }
    (*ds)[place] = d;
    (*js)[place] = j;
    return min(count + 1u, cap);
}

// NeighborGrid::nearest (the neighbour distance is the cell).
fn find_neighbours(i: u32, p: vec2<f32>) {
    near_count = 0u;
    let k = min(params.max_neighbors, MAX_NEIGHBORS);
    var range_sq = params.cell * params.cell;
    let cells = around(p);
    for (var s = 0u; s < cells.count; s++) {
        let b = cells.buckets[s];
        let start = atomicLoad(&starts.data[b]);
        let end = atomicLoad(&starts.data[b + 1u]);
        for (var at = start; at < end; at++) {
            let j = order.data[at];
            if j == i {
                continue;
            }
            let q = way(p, agents.data[j].position);
            let d = dot(q, q);
            if d >= range_sq {
                continue;
            }
            near_count = offer_nearest(&near_d, &near_j, near_count, k, d, j);
            if near_count == k {
                range_sq = min(bitcast<f32>(bitcast<u32>(near_d[k - 1u]) + 1u), range_sq);
            }
        }
    }
}

// Obstacles::near, over the edges in the cells within `range`.
fn find_edges(p: vec2<f32>, range: f32) {
    edge_count = 0u;
    let range_sq = range * range;
    walk_edges(p - vec2<f32>(range), p + vec2<f32>(range));
    for (var e = walk_next(); e >= 0; e = walk_next()) {
        let i = u32(e);
        let v = vertices.data[i];
        let next = vertices.data[v.next].point;
        let side = left_of(v.point, next, p);
        let line_sq = side * side / dot(next - v.point, next - v.point);
        if line_sq >= range_sq || side >= 0.0 {
            continue;
        }
        let d = dist_sq_point_segment(v.point, next, p);
        if d >= range_sq {
            continue;
        }
        // Ties by index keep every edge after those as near (the CPU's stable order), in
        // whatever order the cells give them.
        edge_count = offer_nearest(&edge_d, &edge_v, edge_count, MAX_EDGES, d, i);
    }
}

fn push_line(point: vec2<f32>, direction: vec2<f32>) {
    if line_count < MAX_LINES {
        lines[line_count] = Line(point, direction);
        line_count += 1u;
    }
}

fn leg_left(rel: vec2<f32>, dist_sq: f32, radius: f32) -> vec2<f32> {
    let leg = sqrt(dist_sq - radius * radius);
    return vec2<f32>(rel.x * leg - rel.y * radius, rel.x * radius + rel.y * leg) / dist_sq;
}

fn leg_right(rel: vec2<f32>, dist_sq: f32, radius: f32) -> vec2<f32> {
    let leg = sqrt(dist_sq - radius * radius);
    return vec2<f32>(rel.x * leg + rel.y * radius, -rel.x * radius + rel.y * leg) / dist_sq;
}

// obstacle_lines in src/sim/orca.rs.
fn obstacle_lines(position: vec2<f32>, velocity: vec2<f32>, radius: f32) {
    let inv_horizon = 1.0 / params.time_horizon_obst;
    let radius_sq = radius * radius;
    for (var e = 0u; e < edge_count; e++) {
        var o1 = edge_v[e];
        var o2 = vertices.data[o1].next;
        let rel1 = vertices.data[o1].point - position;
        let rel2 = vertices.data[o2].point - position;
        var covered = false;
        for (var l = 0u; l < line_count; l++) {
            let line = lines[l];
            covered = covered || (det(inv_horizon * rel1 - line.point, line.direction) - inv_horizon * radius >= -EPSILON
                && det(inv_horizon * rel2 - line.point, line.direction) - inv_horizon * radius >= -EPSILON);
        }
        if covered {
            continue;
        }
        let dist_sq1 = dot(rel1, rel1);
        let dist_sq2 = dot(rel2, rel2);
        let obstacle_vector = vertices.data[o2].point - vertices.data[o1].point;
        let s = dot(-rel1, obstacle_vector) / dot(obstacle_vector, obstacle_vector);
        let off = -rel1 - s * obstacle_vector;
        let dist_sq_line = dot(off, off);
        if s < 0.0 && dist_sq1 <= radius_sq {
            if vertices.data[o1].convex != 0u {
                push_line(vec2<f32>(0.0), normalize(vec2<f32>(-rel1.y, rel1.x)));
            }
            continue;
        } else if s > 1.0 && dist_sq2 <= radius_sq {
            if vertices.data[o2].convex != 0u && det(rel2, vertices.data[o2].unit_dir) >= 0.0 {
                push_line(vec2<f32>(0.0), normalize(vec2<f32>(-rel2.y, rel2.x)));
            }
            continue;
        } else if s >= 0.0 && s < 1.0 && dist_sq_line <= radius_sq {
            push_line(vec2<f32>(0.0), -vertices.data[o1].unit_dir);
            continue;
        }
        var left_leg: vec2<f32>;
        var right_leg: vec2<f32>;
        if s < 0.0 && dist_sq_line <= radius_sq {
            if vertices.data[o1].convex == 0u {
                continue;
            }
            o2 = o1;
            left_leg = leg_left(rel1, dist_sq1, radius);
            right_leg = leg_right(rel1, dist_sq1, radius);
        } else if s > 1.0 && dist_sq_line <= radius_sq {
            if vertices.data[o2].convex == 0u {
                continue;
            }
            o1 = o2;
            left_leg = leg_left(rel2, dist_sq2, radius);
            right_leg = leg_right(rel2, dist_sq2, radius);
        } else {
            if vertices.data[o1].convex != 0u {
                left_leg = leg_left(rel1, dist_sq1, radius);
            } else {
                left_leg = -vertices.data[o1].unit_dir;
            }
            if vertices.data[o2].convex != 0u {
                right_leg = leg_right(rel2, dist_sq2, radius);
            } else {
                right_leg = vertices.data[o1].unit_dir;
            }
        }
        let v1 = vertices.data[o1];
        let v2 = vertices.data[o2];
        let left_neighbour = vertices.data[v1.prev];
        var left_foreign = false;
        var right_foreign = false;
        if v1.convex != 0u && det(left_leg, -left_neighbour.unit_dir) >= 0.0 {
            left_leg = -left_neighbour.unit_dir;
            left_foreign = true;
        }
        if v2.convex != 0u && det(right_leg, v2.unit_dir) <= 0.0 {
            right_leg = v2.unit_dir;
            right_foreign = true;
        }
        let left_cutoff = inv_horizon * (v1.point - position);
        let right_cutoff = inv_horizon * (v2.point - position);
        let cutoff_vec = right_cutoff - left_cutoff;
        let same = o1 == o2;
        var t = 0.5;
        if !same {
            t = dot(velocity - left_cutoff, cutoff_vec) / dot(cutoff_vec, cutoff_vec);
        }
        let t_left = dot(velocity - left_cutoff, left_leg);
        let t_right = dot(velocity - right_cutoff, right_leg);
        if (t < 0.0 && t_left < 0.0) || (same && t_left < 0.0 && t_right < 0.0) {
            let unit_w = normalize(velocity - left_cutoff);
            push_line(left_cutoff + radius * inv_horizon * unit_w, vec2<f32>(unit_w.y, -unit_w.x));
            continue;
        } else if t > 1.0 && t_right < 0.0 {
            let unit_w = normalize(velocity - right_cutoff);
            push_line(right_cutoff + radius * inv_horizon * unit_w, vec2<f32>(unit_w.y, -unit_w.x));
            continue;
        }
        let infinity = bitcast<f32>(0x7f800000u);
        var dist_cutoff = infinity;
        if !(t < 0.0 || t > 1.0 || same) {
            let q = velocity - (left_cutoff + t * cutoff_vec);
            dist_cutoff = dot(q, q);
        }
        var dist_left = infinity;
        if t_left >= 0.0 {
            let q = velocity - (left_cutoff + t_left * left_leg);
            dist_left = dot(q, q);
        }
        var dist_right = infinity;
        if t_right >= 0.0 {
            let q = velocity - (right_cutoff + t_right * right_leg);
            dist_right = dot(q, q);
        }
        if dist_cutoff <= dist_left && dist_cutoff <= dist_right {
            let d = -v1.unit_dir;
            push_line(left_cutoff + radius * inv_horizon * vec2<f32>(-d.y, d.x), d);
        } else if dist_left <= dist_right {
            if !left_foreign {
                push_line(left_cutoff + radius * inv_horizon * vec2<f32>(-left_leg.y, left_leg.x), left_leg);
            }
        } else if !right_foreign {
            let d = -right_leg;
            push_line(right_cutoff + radius * inv_horizon * vec2<f32>(-d.y, d.x), d);
        }
    }
}

// sim::scenario::personal_space.
fn personal_space(a: f32, b: f32, distance: f32, relative: vec2<f32>) -> f32 {
    let full = a + b + 2.0 * params.margin;
    if dot(relative, relative) >= TOGETHER * TOGETHER {
        return full;
    }
    return clamp(distance - PERSONAL_SPACE_GIVE, a + b, full);
}

// agent_line in src/sim/orca.rs; `radius` and the other's hold what they keep between them.
fn agent_line(position: vec2<f32>, velocity: vec2<f32>, radius: f32, other: GpuOrcaAgent) {
    let inv_horizon = 1.0 / params.time_horizon;
    let relative_position = other.position - position;
    let relative_velocity = velocity - other.velocity;
    let dist_sq = dot(relative_position, relative_position);
    let combined_radius = radius + other.radius;
    let combined_radius_sq = combined_radius * combined_radius;
    var direction: vec2<f32>;
    var u: vec2<f32>;
    if dist_sq > combined_radius_sq {
        let w = relative_velocity - inv_horizon * relative_position;
        let w_length_sq = dot(w, w);
        let dot1 = dot(w, relative_position);
        if dot1 < 0.0 && dot1 * dot1 > combined_radius_sq * w_length_sq {
            let w_length = sqrt(w_length_sq);
            let unit_w = w / w_length;
            direction = vec2<f32>(unit_w.y, -unit_w.x);
            u = (combined_radius * inv_horizon - w_length) * unit_w;
        } else {
            let leg = sqrt(dist_sq - combined_radius_sq);
            let p = relative_position;
            let r = combined_radius;
            if det(relative_position, w) > 0.0 {
                direction = vec2<f32>(p.x * leg - p.y * r, p.x * r + p.y * leg) / dist_sq;
            } else {
                direction = -vec2<f32>(p.x * leg + p.y * r, -p.x * r + p.y * leg) / dist_sq;
            }
            let dot2 = dot(relative_velocity, direction);
            u = dot2 * direction - relative_velocity;
        }
    } else {
        let inv_dt = 1.0 / params.dt;
        let w = relative_velocity - inv_dt * relative_position;
        let w_length = length(w);
        let unit_w = w / w_length;
        direction = vec2<f32>(unit_w.y, -unit_w.x);
        u = (combined_radius * inv_dt - w_length) * unit_w;
    }
    push_line(velocity + 0.5 * u, direction);
}

struct Program {
    ok: bool,
    result: vec2<f32>,
}

// linear_program1, over `lines` (projected: false) or `projected` (true).
fn line_of(use_projected: bool, k: u32) -> Line {
    if use_projected {
        return projected[k];
    }
    return lines[k];
}

fn linear_program1(use_projected: bool, line_no: u32, radius: f32, opt: vec2<f32>, direction_opt: bool) -> Program {
    let line = line_of(use_projected, line_no);
    let d = dot(line.point, line.direction);
    let discriminant = d * d + radius * radius - dot(line.point, line.point);
    if discriminant < 0.0 {
        return Program(false, vec2<f32>(0.0));
    }
    let sqrt_discriminant = sqrt(discriminant);
    var t_left = -d - sqrt_discriminant;
    var t_right = -d + sqrt_discriminant;
    for (var k = 0u; k < line_no; k++) {
        let other = line_of(use_projected, k);
        let denominator = det(line.direction, other.direction);
        let numerator = det(other.direction, line.point - other.point);
        if abs(denominator) <= EPSILON {
            if numerator < 0.0 {
                return Program(false, vec2<f32>(0.0));
            }
            continue;
        }
        let t = numerator / denominator;
        if denominator >= 0.0 {
            t_right = min(t_right, t);
        } else {
            t_left = max(t_left, t);
        }
        if t_left > t_right {
            return Program(false, vec2<f32>(0.0));
        }
    }
    if direction_opt {
        if dot(opt, line.direction) > 0.0 {
            return Program(true, line.point + t_right * line.direction);
        }
        return Program(true, line.point + t_left * line.direction);
    }
    let t = dot(line.direction, opt - line.point);
    if t < t_left {
        return Program(true, line.point + t_left * line.direction);
    }
    if t > t_right {
        return Program(true, line.point + t_right * line.direction);
    }
    return Program(true, line.point + t * line.direction);
}

struct Outcome {
    // The first line that left no room, or the count when all were met.
    fail: u32,
    result: vec2<f32>,
}

fn linear_program2(use_projected: bool, count: u32, radius: f32, opt: vec2<f32>, direction_opt: bool) -> Outcome {
    var result: vec2<f32>;
    if direction_opt {
        result = opt * radius;
    } else if dot(opt, opt) > radius * radius {
        result = normalize(opt) * radius;
    } else {
        result = opt;
    }
    for (var k = 0u; k < count; k++) {
        let line = line_of(use_projected, k);
        if det(line.direction, line.point - result) > 0.0 {
            let p = linear_program1(use_projected, k, radius, opt, direction_opt);
            if !p.ok {
                return Outcome(k, result);
            }
            result = p.result;
        }
    }
    return Outcome(count, result);
}

fn linear_program3(obstacle_count: u32, begin: u32, radius: f32, start: vec2<f32>) -> vec2<f32> {
    var result = start;
    var distance = 0.0;
    for (var i = begin; i < line_count; i++) {
        let li = lines[i];
        if det(li.direction, li.point - result) > distance {
            projected_count = 0u;
            for (var k = 0u; k < obstacle_count; k++) {
                projected[projected_count] = lines[k];
                projected_count += 1u;
            }
            for (var j = obstacle_count; j < i; j++) {
                let lj = lines[j];
                let determinant = det(li.direction, lj.direction);
                var point: vec2<f32>;
                if abs(determinant) <= EPSILON {
                    if dot(li.direction, lj.direction) > 0.0 {
                        continue;
                    }
                    point = 0.5 * (li.point + lj.point);
                } else {
                    point = li.point + (det(lj.direction, li.point - lj.point) / determinant) * li.direction;
                }
                projected[projected_count] = Line(point, normalize(lj.direction - li.direction));
                projected_count += 1u;
            }
            let kept = result;
            let towards = vec2<f32>(-li.direction.y, li.direction.x);
            let o = linear_program2(true, projected_count, radius, towards, true);
            result = o.result;
            if o.fail < projected_count {
                result = kept;
            }
            distance = det(li.direction, li.point - result);
        }
    }
    return result;
}

// sim::density: Weidmann's speed at `density` per square metre, as a fraction of the free
// speed.
fn weidmann(density: f32) -> f32 {
    if density <= 0.0 {
        return 1.0;
    }
    return clamp(1.0 - exp(-WEIDMANN_GAMMA * (1.0 / density - 1.0 / JAM_DENSITY)), 0.0, 1.0);
}

// density::sample: point k of the half disc ahead of radius 1, as (forward, left).
fn ahead_sample(k: u32) -> vec2<f32> {
    let ring = k / SAMPLE_RAYS;
    let ray = k % SAMPLE_RAYS;
    let r = sqrt((f32(ring) + 0.5) / f32(SAMPLE_RINGS));
    let a = PI * ((f32(ray) + 0.5) / f32(SAMPLE_RAYS) - 0.5);
    return vec2<f32>(r * cos(a), r * sin(a));
}

// Whether the way from `position` to `q` crosses none of the edges facing the agent.
fn in_sight(position: vec2<f32>, q: vec2<f32>) -> bool {
    for (var e = 0u; e < edge_count; e++) {
        let v = vertices.data[edge_v[e]];
        let c = v.point;
        let d = vertices.data[v.next].point;
        if left_of(c, d, position) * left_of(c, d, q) < 0.0 && left_of(position, q, c) * left_of(position, q, d) < 0.0 {
            return false;
        }
    }
    return true;
}

// Simulation::slowed_by_density with density::density_ahead, over this agent's neighbours
// and facing edges.
fn slowed_by_density(i: u32, position: vec2<f32>, preferred: vec2<f32>) -> vec2<f32> {
    let speed = length(preferred);
    if speed < MOVING {
        return preferred;
    }
    let forward = preferred / speed;
    let reach = min(AHEAD_RADIUS, params.cell);
    var radius_sq = reach * reach;
    let k = min(params.max_neighbors, MAX_NEIGHBORS);
    if near_count == k && near_count > 0u {
        radius_sq = min(radius_sq, near_d[near_count - 1u]);
    }
    var density = 0.0;
    if radius_sq > 0.0 {
        let radius = sqrt(radius_sq);
        let left = vec2<f32>(-forward.y, forward.x);
        var visible = 0u;
        for (var s = 0u; s < SAMPLE_RINGS * SAMPLE_RAYS; s++) {
            let at = ahead_sample(s) * radius;
            visible += u32(in_sight(position, position + forward * at.x + left * at.y));
        }
        let share = max(f32(visible) / f32(SAMPLE_RINGS * SAMPLE_RAYS), MIN_VISIBLE);
        var count = 0u;
        for (var n = 0u; n < near_count; n++) {
            let other = agents.data[near_j[n]];
            let q = position + way(position, other.position);
            // Not those coming against it (density::density_ahead).
            if near_d[n] <= radius_sq && dot(q - position, forward) > 0.0 && dot(other.velocity, forward) >= -ONCOMING && in_sight(position, q) {
                count += 1u;
            }
        }
        density = f32(count) / (share * 0.5 * PI * radius * radius);
    }
    return clamp_length_max(preferred, progress.data[i].speed * weidmann(density));
}

// Simulation::oncoming: whether a neighbour ahead comes against the preferred velocity.
fn oncoming(position: vec2<f32>, preferred: vec2<f32>) -> bool {
    for (var n = 0u; n < near_count; n++) {
        let other = agents.data[near_j[n]];
        if dot(way(position, other.position), preferred) > 0.0 && dot(other.velocity, preferred) < -ONCOMING * length(preferred) {
            return true;
        }
    }
    return false;
}

const NOT_QUEUEING: u32 = 0u;
const MY_TURN: u32 = 1u;
const THEIR_TURN: u32 = 2u;

// Simulation::queue: whether agent i, in `group`, is a pedestrian following waypoints.
fn queues(group: u32) -> bool {
    return params.pedestrian != 0u && groups.data[group].kind == WAYPOINTS;
}

// Simulation::turn and goes_first: of agent i (queueing in `group`, at `waypoint`) and its
// neighbour j, whose turn it is where j is in the same queue and walks the same way.
fn queue_turn(i: u32, group: u32, waypoint: u32, j: u32, to: vec2<f32>, mine: vec2<f32>, theirs: vec2<f32>) -> u32 {
    let pj = progress.data[j];
    if pj.group != group || dot(mine, theirs) <= 0.0 {
        return NOT_QUEUEING;
    }
    let ahead = dot(to, mine + theirs) * 0.5;
    var first: bool;
    if waypoint != pj.waypoint {
        first = waypoint > pj.waypoint;
    } else if abs(ahead) > QUEUE_TIE {
        first = ahead < 0.0;
    } else {
        first = mix(i) > mix(j);
    }
    return select(THEIR_TURN, MY_TURN, first);
}

// held_to_its_way in sim::scenario.
fn held_to_its_way(velocity: vec2<f32>, to: vec2<f32>, heading: vec2<f32>) -> vec2<f32> {
    if dot(to, heading) <= 0.0 {
        return velocity;
    }
    return velocity - to * min(dot(velocity, to) / dot(to, to), 0.0);
}

// Vec2::normalize_or_zero: times the reciprocal of the length, as glam does.
fn normalize_or_zero(v: vec2<f32>) -> vec2<f32> {
    let length = sqrt(dot(v, v));
    let reciprocal = 1.0 / length;
    if length > 0.0 && reciprocal > 0.0 {
        return v * reciprocal;
    }
    return vec2<f32>(0.0);
}

// Vec2::clamp_length_max.
fn clamp_length_max(v: vec2<f32>, max: f32) -> vec2<f32> {
    let length_sq = dot(v, v);
    if length_sq > max * max {
        return max * (v / sqrt(length_sq));
    }
    return v;
}

@compute @workgroup_size(64)
fn velocities(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= params.agent_count {
        return;
    }
    let me = agents.data[i];
    let radius = me.radius + params.margin;
    find_neighbours(i, me.position);
    find_edges(me.position, params.time_horizon_obst * me.max_speed + me.radius);
    var preferred = me.preferred;
    if params.pedestrian != 0u {
        preferred = slowed_by_density(i, me.position, preferred);
    }
    var meets = near_count > 0u;
    if params.keep_right_oncoming != 0u {
        meets = oncoming(me.position, preferred);
    }
    if meets {
        // Meeting others, keep a little to the right.
        let c = params.keep_right_cos;
        let s = params.keep_right_sin;
        preferred = vec2<f32>(c * preferred.x + s * preferred.y, c * preferred.y - s * preferred.x);
    }
    line_count = 0u;
    obstacle_lines(me.position, me.velocity, radius);
    let obstacle_count = line_count;
    let heading = normalize_or_zero(me.preferred);
    let group = progress.data[i].group;
    let waypoint = progress.data[i].waypoint;
    let queueing = queues(group);
    for (var n = 0u; n < near_count; n++) {
        let j = near_j[n];
        var other = agents.data[j];
        let to = way(me.position, other.position);
        var turn = NOT_QUEUEING;
        if queueing {
            turn = queue_turn(i, group, waypoint, j, to, heading, normalize_or_zero(other.preferred));
        }
        if turn == MY_TURN {
            // Those behind make way for it.
            continue;
        }
        if turn == THEIR_TURN {
            other.velocity = held_to_its_way(other.velocity, to, heading);
        }
        other.position = me.position + to;
        if params.pedestrian != 0u {
            other.radius = personal_space(me.radius, other.radius, sqrt(near_d[n]), me.velocity - other.velocity) - radius;
        } else {
            other.radius += params.margin;
        }
        agent_line(me.position, me.velocity, radius, other);
    }
    let o = linear_program2(false, line_count, me.max_speed, preferred, false);
    var result = o.result;
    if o.fail < line_count {
        result = linear_program3(obstacle_count, o.fail, me.max_speed, result);
    }
    new_velocities.data[i] = result;
}
