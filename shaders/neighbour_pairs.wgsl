// The collision avoidance on every pair within a cutoff (SPEC §3.2.1), observed after the
// neighbour search (neighbours.wgsl) has listed each robot's neighbours in ascending order:
// `observe_robots` (a workgroup per 64 robots of one copy) takes each robot's pairs within the
// cutoff, keeps the partners that came inside the safety distance, and reduces the closest
// approach and the pairs per robot over the workgroup in a fixed tree order, for `observe`
// (metrics.wgsl) to fold. Each robot sums its pairs into its RMP in the reduction
// (reduce.wgsl), and the centralized solve takes their couplings μ n nᵀ, both from
// neighbour_term.wgsl. CPU twin: src/batch/cpu/neighbours.rs.
#import pair_leaf
#import robot_state
#import neighbour_term

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> pairs: array<PairLeaf>;
@group(0) @binding(2) var<storage, read> positions: array<real>;
@group(0) @binding(3) var<storage, read> velocities: array<real>;
@group(0) @binding(4) var<storage, read> lists: array<u32>;  // [B][capacity]
@group(0) @binding(5) var<storage, read> list_starts: array<u32>;  // [B][N + 1]
@group(0) @binding(6) var<storage, read_write> closest: array<real>; // [B][workgroups per copy]
@group(0) @binding(7) var<storage, read_write> counted: array<u32>; // [B][workgroups per copy][3]: most, total, inside
@group(0) @binding(8) var<storage, read_write> partners: array<u32>; // [B][N][PARTNERS + 1]
@group(0) @binding(9) var<storage, read> radii: array<real>;  // neighbour_term.wgsl's

// Partners inside the safety distance a robot keeps (with a higher index); the word after them
// is 1 once a robot had more.
const PARTNERS: u32 = 4u;
const NO_PARTNER: u32 = 0xffffffffu;
const NO_DISTANCE: real = 3.0e38;

// Adds j to robot k's partners inside the safety distance, once.
fn keep_partner(k: u32, j: u32) {
    let base = k * (PARTNERS + 1u);
    for (var s = 0u; s < PARTNERS; s++) {
        let held = partners[base + s];
        if held == j {
            return;
        }
        if held == NO_PARTNER {
            partners[base + s] = j;
            return;
        }
    }
    partners[base + PARTNERS] = 1u;
}

var<workgroup> lowest: array<real, 64>;
var<workgroup> most: array<u32, 64>;
var<workgroup> total: array<u32, 64>;
var<workgroup> inside: array<u32, 64>;

@compute @workgroup_size(64)
fn observe_robots(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let per_copy = robot_workgroups(params);
    let w = wg.y * groups.x + wg.x;
    let b = w / per_copy;
    if b >= params.batch {
        return;
    }
    let i = (w % per_copy) * WORKGROUP + t;
    var low = NO_DISTANCE;
    var within = 0u;
    var hits = 0u;
    if i < params.robots {
        let k = b * params.robots + i;
        let x = robot_state(true, b, i);
        let safety = pair_leaf(b, params.pairs).scale;
        let list = neighbour_list(b, i);
        let count = neighbour_count(b, i);
        for (var e = 0u; e < count; e++) {
            let j = lists[list + e];
            let rho = length(x - robot_state(true, b, j));
            if rho < params.cutoff {
                within++;
                if j > i {
                    low = min(low, rho);
                    if rho < pair_safety(safety, i, j) {
                        hits++;
                        keep_partner(k, j);
                    }
                }
            }
        }
    }
    lowest[t] = low;
    most[t] = within;
    total[t] = within;
    inside[t] = hits;
    workgroupBarrier();
    for (var stride = WORKGROUP / 2u; stride > 0u; stride = stride / 2u) {
        if t < stride {
            lowest[t] = min(lowest[t], lowest[t + stride]);
            most[t] = max(most[t], most[t + stride]);
            total[t] = total[t] + total[t + stride];
            inside[t] = inside[t] + inside[t + stride];
        }
        workgroupBarrier();
    }
    if t == 0u {
        closest[w] = lowest[0];
        counted[3u * w] = most[0];
        counted[3u * w + 1u] = total[0];
        counted[3u * w + 2u] = inside[0];
    }
}
