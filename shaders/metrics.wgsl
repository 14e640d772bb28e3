// Stage 4's metrics, accumulated on the device step after step (SPEC §6 and the run summary):
// `observe` (a segment of copy_lanes threads per copy) takes the closest approach over pair leaves, flags every
// collision and obstacle leaf whose pair came inside its safety distance, the worst relative
// edge error and, with a neighbour collision, folds observe_robots' workgroups
// (neighbour_pairs.wgsl) into the closest approach and the pairs per robot; `observe_jerk`
// (a segment per copy, or per 64 robots of one) adds their |a_k − a_{k−1}|² / dt of the
// accelerations at the start of each step; `monitor` (a segment per copy) adds the leaves'
// energies of the step's first evaluation into the Lyapunov function V (SPEC §6) and keeps its
// largest rise. `observe` also keeps the steps of the first observation with a collision and
// of the first at which every fixed or circling goal's robot was within GOAL_REACHED of it.
// Reductions are in a fixed tree order.
// CPU twin: src/batch/cpu/metrics.rs.
#import pair_leaf
#import unary

struct RunMetrics {
    min_distance: real,
    edge_max: real,
    edge_sum: real,
    edge_final: real,
    observations: u32,
    neighbours_most: u32,     // the most pairs within the cutoff one robot had
    neighbours_total_lo: u32, // pairs within the cutoff, summed over robots and observations,
    neighbours_total_hi: u32, // as a 64-bit count
    first_collision: u32,     // the step of the first observation with a pair inside its safety distance
    goals_reached: u32,       // the step of the first at which every goal's robot was at its goal
}

const NO_STEP: u32 = 0xffffffffu;
// A robot is at its goal within this distance (twin: GOAL_REACHED in src/sim/metrics.rs).
const GOAL_REACHED: real = 0.05;

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> clock: Clock;
@group(0) @binding(2) var<storage, read> pairs: array<PairLeaf>;
@group(0) @binding(3) var<storage, read> unaries: array<UnaryEntry>;
@group(0) @binding(4) var<storage, read> positions: array<real>;
@group(0) @binding(5) var<storage, read> accelerations: array<real>;
@group(0) @binding(6) var<storage, read_write> run: array<RunMetrics>;
@group(0) @binding(7) var<storage, read_write> collided: array<atomic<u32>>; // a bit per leaf [B][P + U], sticky
@group(0) @binding(8) var<storage, read_write> previous: array<real>; // a at the last step start
@group(0) @binding(9) var<storage, read_write> jerk: array<real>;     // [B][workgroups per copy]
@group(0) @binding(10) var<storage, read> energies: array<real>;      // [B P], then [B][N]
@group(0) @binding(11) var<storage, read_write> monitors: array<Monitor>;
@group(0) @binding(12) var<storage, read> closest: array<real>; // neighbour_pairs.wgsl's, [B][W]
@group(0) @binding(13) var<storage, read> counted: array<u32>;  // [B][W][3]: most, total, inside
@group(0) @binding(14) var<storage, read> unary_params: array<UnaryParams>;
@group(0) @binding(15) var<storage, read> unary_centers: array<real>; // [U][d]

// A copy's Lyapunov monitor (twin: Monitor in src/batch/gpu/tables.rs).
struct Monitor {
    initial: real,
    last: real,
    max_increase: real,
    count: u32, // states monitored
    pad: u32,
}

const NO_DISTANCE: real = 3.0e38;

fn position(b: u32, r: u32) -> vec3<real> {
    var v = vec3<real>(0.0);
    for (var c = 0u; c < params.dim; c++) {
        v[c] = positions[soa(params, c, b, r)];
    }
    return v;
}

// Raises leaf slot k's collision flag.
fn raise(k: u32) {
    atomicOr(&collided[k / 32u], 1u << (k % 32u));
}

var<workgroup> lowest: array<real, 64>;
var<workgroup> highest: array<real, 64>;
var<workgroup> mosts: array<u32, 64>;
var<workgroup> totals: array<u32, 64>;
var<workgroup> inside: array<u32, 64>;
var<workgroup> farthest: array<real, 64>;

@compute @workgroup_size(64)
fn observe(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let lanes = copy_lanes(params);
    let lane = t % lanes;
    let b = (wg.y * groups.x + wg.x) * (WORKGROUP / lanes) + t / lanes;
    // Threads past the last copy take part in the reductions with nothing to add.
    let copies = select(0u, 1u, b < params.batch);
    let leaves = params.pairs + params.unaries;
    var low = NO_DISTANCE;
    var high: real = -1.0;
    var hits = 0u;
    // The farthest goal robot from its goal (negative: no such goal).
    var far: real = -1.0;
    for (var p = lane; p < params.pairs * copies; p += lanes) {
        let leaf = pair_leaf(b, p);
        let rho = length(position(b, leaf.i) - position(b, leaf.j));
        low = min(low, rho);
        if leaf.kind == 0u && rho < leaf.scale {
            raise(b * leaves + p);
            hits++;
        } else if leaf.kind == 1u {
            high = max(high, abs(rho - leaf.offset) / leaf.offset);
        } else if leaf.kind == 2u {
            high = max(high, abs(rho - leaf.length) / leaf.length);
        }
    }
    for (var u = lane; u < params.unaries * copies; u += lanes) {
        let leaf = unary_leaf(b, u);
        let x = position(b, leaf.e.robot);
        if leaf.p.kind == 3u && length(x - leaf.center) < leaf.p.radius {
            raise(b * leaves + params.pairs + u);
            hits++;
        }
        if leaf.p.kind <= 1u && leaf.p.goal <= 1u {
            far = max(far, length(x - goal_point(leaf, clock_time(params, clock))));
        }
    }
    var most = 0u;
    var total = 0u;
    if params.neighbours == 1u && copies == 1u {
        let per_copy = robot_workgroups(params);
        for (var w = lane; w < per_copy; w += lanes) {
            low = min(low, closest[b * per_copy + w]);
            hits += counted[3u * (b * per_copy + w) + 2u];
            most = max(most, counted[3u * (b * per_copy + w)]);
            total += counted[3u * (b * per_copy + w) + 1u];
        }
    }
    lowest[t] = low;
    highest[t] = high;
    mosts[t] = most;
    totals[t] = total;
    inside[t] = hits;
    farthest[t] = far;
    workgroupBarrier();
    for (var stride = lanes / 2u; stride > 0u; stride = stride / 2u) {
        if lane < stride {
            lowest[t] = min(lowest[t], lowest[t + stride]);
            highest[t] = max(highest[t], highest[t + stride]);
            mosts[t] = max(mosts[t], mosts[t + stride]);
            totals[t] += totals[t + stride];
            inside[t] += inside[t + stride];
            farthest[t] = max(farthest[t], farthest[t + stride]);
        }
        workgroupBarrier();
    }
    if lane == 0u && copies == 1u {
        var m = run[b];
        if m.observations == 0u {
            m.min_distance = NO_DISTANCE;
            m.edge_max = -1.0;
            m.edge_sum = 0.0;
            m.first_collision = NO_STEP;
            m.goals_reached = NO_STEP;
        }
        if inside[t] > 0u && m.first_collision == NO_STEP {
            m.first_collision = clock.step;
        }
        if farthest[t] >= 0.0 && farthest[t] <= GOAL_REACHED && m.goals_reached == NO_STEP {
            m.goals_reached = clock.step;
        }
        m.min_distance = min(m.min_distance, lowest[t]);
        m.edge_max = max(m.edge_max, highest[t]);
        m.edge_sum = m.edge_sum + max(highest[t], 0.0);
        m.edge_final = highest[t];
        m.observations = m.observations + 1u;
        m.neighbours_most = max(m.neighbours_most, mosts[t]);
        let lo = m.neighbours_total_lo + totals[t];
        m.neighbours_total_hi += select(0u, 1u, lo < m.neighbours_total_lo);
        m.neighbours_total_lo = lo;
        run[b] = m;
    }
}

var<workgroup> changes: array<real, 64>;

// Segments of `copy_lanes` threads, each a copy's robots or 64 of them: their changes summed in
// a fixed tree order.
@compute @workgroup_size(64)
fn observe_jerk(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let lanes = copy_lanes(params);
    let lane = t % lanes;
    let per_copy = robot_workgroups(params);
    // The segment's copy and its block of robots.
    let segment = (wg.y * groups.x + wg.x) * (WORKGROUP / lanes) + t / lanes;
    let b = segment / per_copy;
    let r = (segment % per_copy) * lanes + lane;
    var change: real = 0.0;
    if b < params.batch && r < params.robots {
        for (var c = 0u; c < params.dim; c++) {
            let i = soa(params, c, b, r);
            let a = accelerations[i];
            change = change + (a - previous[i]) * (a - previous[i]);
            previous[i] = a;
        }
    }
    changes[t] = change;
    workgroupBarrier();
    for (var stride = lanes / 2u; stride > 0u; stride = stride / 2u) {
        if lane < stride {
            changes[t] += changes[t + stride];
        }
        workgroupBarrier();
    }
    if lane == 0u && b < params.batch && clock.step > 0u {
        jerk[segment] = jerk[segment] + changes[t] / params.dt;
    }
}

var<workgroup> energy_sums: array<real, 64>;

@compute @workgroup_size(64)
fn monitor(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let lanes = copy_lanes(params);
    let lane = t % lanes;
    let b = (wg.y * groups.x + wg.x) * (WORKGROUP / lanes) + t / lanes;
    let copies = select(0u, 1u, b < params.batch);
    // Each thread adds a fixed stride of the copy's pair energies, then of its robots' (their
    // unary leaves' and neighbour pairs', reduce.wgsl), in order.
    var sum: real = 0.0;
    for (var p = lane; p < params.pairs * copies; p += lanes) {
        sum += energies[b * params.pairs + p];
    }
    for (var r = lane; r < params.robots * copies; r += lanes) {
        sum += energies[params.batch * params.pairs + b * params.robots + r];
    }
    energy_sums[t] = sum;
    workgroupBarrier();
    for (var half = lanes / 2u; half > 0u; half /= 2u) {
        if lane < half {
            energy_sums[t] += energy_sums[t + half];
        }
        workgroupBarrier();
    }
    if lane == 0u && copies == 1u {
        let v = energy_sums[t];
        var m = monitors[b];
        if m.count == 0u {
            m.initial = v;
        } else {
            m.max_increase = max(m.max_increase, max(v - m.last, 0.0));
        }
        m.last = v;
        m.count += 1u;
        monitors[b] = m;
    }
}
