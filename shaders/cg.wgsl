// Stage 3 for centralized RMPflow (SPEC §4), shared by its two forms (cg_solve.wgsl, and
// cg_refine.wgsl with its wide scalar): the coupled root system M y = rhs of each copy, solved
// by preconditioned conjugate gradients. M is never formed: M p sums each robot's own block (from the
// reduction) and, over its CSR range and its neighbour list, the pair couplings −μ n nᵀ p_other. The preconditioner
// is block-Jacobi: each robot's own block, or its group's block where it is in a formation. One workgroup solves one copy from start to
// finish: its threads share the robots, meet at barriers between the phases of a round, and
// reduce the dot products in a fixed tree order (bit-identical runs). A solve stops once
// |r| ≤ params.cg_tolerance · |rhs|, or after params.cg_max_rounds rounds; the rounds are
// counted. CPU twin: src/batch/cpu/cg.rs.
#import pair_leaf
#import robot_state
#import neighbour_term
#import rmp
#import held



@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> pairs: array<PairLeaf>;
@group(0) @binding(2) var<storage, read> offsets: array<u32>;
@group(0) @binding(3) var<storage, read> entries: array<u32>;
@group(0) @binding(4) var<storage, read> slots: array<real>;
@group(0) @binding(5) var<storage, read> rmps: array<real>;
@group(0) @binding(6) var<storage, read_write> accelerations: array<real>; // the iterate x
@group(0) @binding(7) var<storage, read_write> vectors: array<real>;       // r, z, p, q, rhs: [5][d][B][N]
@group(0) @binding(8) var<storage, read_write> scalars: array<CgScalars>;
@group(0) @binding(9) var<storage, read_write> singular: array<atomic<u32>>; // a bit per robot
@group(0) @binding(10) var<storage, read_write> coefficients: array<vec2<real>>; // [B][LANCZOS_ROUNDS]
@group(0) @binding(11) var<storage, read> grouping: array<u32>; // group starts [G + 1], factor offsets [G + 1]
@group(0) @binding(12) var<storage, read_write> factors: array<real>; // [B][table]
@group(0) @binding(13) var<storage, read> positions: array<real>;  // for the neighbour couplings
@group(0) @binding(14) var<storage, read> velocities: array<real>;
@group(0) @binding(15) var<storage, read> lists: array<u32>;       // the neighbour search's
@group(0) @binding(16) var<storage, read> list_starts: array<u32>;
@group(0) @binding(17) var<storage, read> held: array<u32>;          // a held coordinate per robot (reduce.wgsl)
@group(0) @binding(18) var<storage, read> radii: array<real>;        // neighbour_term.wgsl's

const R: u32 = 0u;
const Z: u32 = 1u;
const P: u32 = 2u;
const Q: u32 = 3u;
const RHS: u32 = 4u;

fn state_len() -> u32 {
    return params.dim * params.batch * params.robots;
}

// Vectors are read and written component by component without a loop: llvmpipe caps the
// loop iterations of one invocation all together (at 65,535), and a long solve should spend
// that budget on rounds.
fn vector(which: u32, b: u32, i: u32) -> vec3<real> {
    let o = which * state_len();
    var v = vec3<real>(vectors[o + soa(params, 0u, b, i)], vectors[o + soa(params, 1u, b, i)], 0.0);
    if params.dim == 3u {
        v.z = vectors[o + soa(params, 2u, b, i)];
    }
    return v;
}

fn set_vector(which: u32, b: u32, i: u32, v: vec3<real>) {
    let o = which * state_len();
    vectors[o + soa(params, 0u, b, i)] = v.x;
    vectors[o + soa(params, 1u, b, i)] = v.y;
    if params.dim == 3u {
        vectors[o + soa(params, 2u, b, i)] = v.z;
    }
}

fn iterate(b: u32, i: u32) -> vec3<real> {
    var v = vec3<real>(accelerations[soa(params, 0u, b, i)], accelerations[soa(params, 1u, b, i)], 0.0);
    if params.dim == 3u {
        v.z = accelerations[soa(params, 2u, b, i)];
    }
    return v;
}

fn set_iterate(b: u32, i: u32, v: vec3<real>) {
    accelerations[soa(params, 0u, b, i)] = v.x;
    accelerations[soa(params, 1u, b, i)] = v.y;
    if params.dim == 3u {
        accelerations[soa(params, 2u, b, i)] = v.z;
    }
}

fn block_times(m: array<real, 6>, v: vec3<real>) -> vec3<real> {
    return vec3<real>(m[0] * v.x + m[1] * v.y + m[2] * v.z, m[1] * v.x + m[3] * v.y + m[4] * v.z, m[2] * v.x + m[4] * v.y + m[5] * v.z);
}


var<workgroup> partial: array<vec2<real>, 64>;
var<workgroup> stop: u32;
// (α_j, β_j) of the first rounds, for the condition estimate (src/batch/lanczos.rs): kept per
// copy in `coefficients` as the rounds run, copied here to be read.
var<workgroup> lanczos: array<vec2<real>, 256>;

const LANCZOS_ROUNDS: u32 = 256u;
const BISECTIONS: u32 = 64u;

// T[j][j] and T[j][j+1] of the Lanczos tridiagonal.
fn lanczos_diagonal(j: u32) -> real {
    let r = lanczos[j];
    if j == 0u {
        return 1.0 / r.x;
    }
    let previous = lanczos[j - 1u];
    return 1.0 / r.x + previous.y / previous.x;
}

fn lanczos_off(j: u32) -> real {
    return sqrt(lanczos[j].y) / lanczos[j].x;
}

// How many eigenvalues of the k×k tridiagonal lie below x (Sturm count).
fn eigenvalues_below(x: real, k: u32) -> u32 {
    var count = 0u;
    var d: real = 1.0;
    for (var j = 0u; j < k; j++) {
        var coupling: real = 0.0;
        if j > 0u {
            coupling = lanczos_off(j - 1u) * lanczos_off(j - 1u) / d;
        }
        d = lanczos_diagonal(j) - x - coupling;
        if d == 0.0 {
            d = -1e-30; // a zero pivot counts as an eigenvalue at x
        }
        if d < 0.0 {
            count += 1u;
        }
    }
    return count;
}

// Copy b's κ̂ from the first `rounds` rounds of its solve (read on thread 0; every thread must
// call it).
fn estimate(b: u32, t: u32, rounds: u32) -> real {
    for (var j = t; j < min(rounds, LANCZOS_ROUNDS); j += WORKGROUP) {
        lanczos[j] = coefficients[b * LANCZOS_ROUNDS + j];
    }
    workgroupBarrier();
    var kappa: real = 1.0;
    if t == 0u {
        kappa = condition(rounds);
    }
    workgroupBarrier();
    return kappa;
}

// κ̂ = λ_max(T) / λ_min(T) from the first k rounds; REAL_MAX where a round broke down.
fn condition(rounds: u32) -> real {
    let k = min(rounds, LANCZOS_ROUNDS);
    if k == 0u {
        return 1.0;
    }
    var lo = REAL_MAX;
    var hi = -REAL_MAX;
    for (var j = 0u; j < k; j++) {
        if !(lanczos[j].x > 0.0) || lanczos[j].y < 0.0 {
            return REAL_MAX;
        }
        var radius: real = 0.0;
        if j > 0u {
            radius += lanczos_off(j - 1u);
        }
        if j + 1u < k {
            radius += lanczos_off(j);
        }
        lo = min(lo, lanczos_diagonal(j) - radius);
        hi = max(hi, lanczos_diagonal(j) + radius);
    }
    var extremes = vec2<real>(0.0);
    for (var e = 0u; e < 2u; e++) {
        let wanted = select(k, 1u, e == 0u);
        var a = lo;
        var b = hi;
        for (var step = 0u; step < BISECTIONS; step++) {
            let mid = (a + b) * 0.5;
            if eigenvalues_below(mid, k) >= wanted {
                b = mid;
            } else {
                a = mid;
            }
        }
        extremes[e] = b;
    }
    // κ̂ ≥ 1 for a positive definite T; anything else (a NaN among the rounds) is untrusted.
    let kappa = extremes.y / extremes.x;
    return select(REAL_MAX, kappa, extremes.x > 0.0 && finite(kappa) && kappa >= 1.0);
}

// A CSR entry's pair coupling −μ n nᵀ in copy b: the robot at its other end (NO_ROBOT for a
// unary slot, which couples no one), μ and n.
struct Coupling {
    other: u32,
    mu: real,
    n: vec3<real>,
}

const NO_ROBOT: u32 = 0xffffffffu;

fn coupling(b: u32, entry: u32) -> Coupling {
    if (entry & ENTRY_UNARY) != 0u {
        return Coupling(NO_ROBOT, 0.0, vec3<real>(0.0));
    }
    let p = entry / 2u;
    let leaf = pair_leaf(b, p);
    let o = (b * params.pairs + p) * SLOT;
    let n = vec3<real>(slots[o + 9u], slots[o + 10u], slots[o + 11u]);
    return Coupling(select(leaf.i, leaf.j, entry % 2u == 0u), slots[o + 6u], n);
}

// Robot i's e-th neighbour of the neighbour collision and their coupling, recomputed from the
// state (neighbour_term.wgsl) rather than stored.
fn neighbour_coupling(near: Neighbourhood, b: u32, i: u32, e: u32) -> Coupling {
    let t = neighbour_term_at(near, b, i, e, false);
    return Coupling(t.j, t.mu, t.n);
}

// Robot i's row of M p for copy b: its own block plus the pair couplings −μ n nᵀ p_other, the
// listed pairs' and then the neighbours'.
fn metric_times_p(b: u32, i: u32) -> vec3<real> {
    var q = block_times(robot_metric(b * params.robots + i), vector(P, b, i));
    for (var e = offsets[i]; e < offsets[i + 1u]; e++) {
        let c = coupling(b, entries[e]);
        if c.other != NO_ROBOT {
            q = q - c.n * (c.mu * dot(c.n, vector(P, b, c.other)));
        }
    }
    if params.neighbours == 1u {
        let near = neighbourhood(b, i, robot_state(true, b, i), robot_state(false, b, i));
        for (var e = 0u; e < near.count; e++) {
            let c = neighbour_coupling(near, b, i, e);
            q = q - c.n * (c.mu * dot(c.n, vector(P, b, c.other)));
        }
    }
    let c = held_coordinate(i);
    if c != NO_HELD {
        q[c] = 0.0; // a held coordinate's row of the restricted system
    }
    return q;
}

// The largest (|a|², robot) over the workgroup, the first robot of equals, for every thread.
fn workgroup_argmax(t: u32, value: vec2<real>) -> vec2<real> {
    partial[t] = value;
    workgroupBarrier();
    for (var stride = WORKGROUP / 2u; stride > 0u; stride = stride / 2u) {
        if t < stride {
            let other = partial[t + stride];
            if other.x > partial[t].x || (other.x == partial[t].x && other.y < partial[t].y) {
                partial[t] = other;
            }
        }
        workgroupBarrier();
    }
    let best = partial[0];
    workgroupBarrier();
    return best;
}

// The sum over the workgroup of each thread's `value`, in a fixed tree order, for every thread.
fn workgroup_sum(t: u32, value: vec2<real>) -> vec2<real> {
    partial[t] = value;
    workgroupBarrier();
    for (var stride = WORKGROUP / 2u; stride > 0u; stride = stride / 2u) {
        if t < stride {
            partial[t] = partial[t] + partial[t + stride];
        }
        workgroupBarrier();
    }
    let sum = partial[0];
    workgroupBarrier();
    return sum;
}

// Robot i's force f in copy b, from the reduction.
fn force(b: u32, i: u32) -> vec3<real> {
    return robot_force(b * params.robots + i);
}

// The preconditioner's groups (SPEC §4.1; twin: src/batch/cpu/precondition.rs): runs of
// consecutive robots of one formation, grouping[g]..grouping[g + 1]; a group of two or more
// robots has its block of M — own blocks and the couplings −μ n nᵀ among them — factored by
// dense Cholesky into `factors` once per solve (`factor`, one thread per copy and group), and
// z = P⁻¹ r solved with it in every round (`precondition_groups`). A block that is not
// positive definite keeps a zero first pivot, and its robots keep their own blocks' z.
const GROUP_MAX: u32 = 8u;

fn factor_base(b: u32, g: u32) -> u32 {
    let offsets = params.groups + 1u;
    return b * grouping[offsets + params.groups] + grouping[offsets + g];
}

// Entry (u, v) of a packed symmetric 3×3 block (xx, xy, xz, yy, yz, zz).
fn packed(m: array<real, 6>, u: u32, v: u32) -> real {
    var block = m;
    return block[packed_index(u, v)];
}

@compute @workgroup_size(64)
fn factor(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = flat_index(id, groups);
    if k >= params.batch * params.groups {
        return;
    }
    let b = k / params.groups;
    let g = k % params.groups;
    let start = grouping[g];
    let end = grouping[g + 1u];
    if end - start < 2u {
        return;
    }
    let d = params.dim;
    let n = (end - start) * d;
    let o = factor_base(b, g);
    for (var e = 0u; e < n * n; e++) {
        factors[o + e] = 0.0;
    }
    for (var a = start; a < end; a++) {
        let row = (a - start) * d;
        let m = robot_metric(b * params.robots + a);
        for (var u = 0u; u < d; u++) {
            for (var v = 0u; v < d; v++) {
                factors[o + (row + u) * n + row + v] = packed(m, u, v);
            }
        }
        for (var e = offsets[a]; e < offsets[a + 1u]; e++) {
            let c = coupling(b, entries[e]);
            if c.other == NO_ROBOT || c.other < start || c.other >= a {
                continue; // a unary slot, outside the group, or above the diagonal
            }
            let col = (c.other - start) * d;
            for (var u = 0u; u < d; u++) {
                for (var v = 0u; v < d; v++) {
                    if u == held_coordinate(a) || v == held_coordinate(c.other) {
                        continue; // a held coordinate's row and column (reduce.wgsl's hold)
                    }
                    factors[o + (row + u) * n + col + v] -= c.mu * c.n[u] * c.n[v];
                }
            }
        }
    }
    var scale: real = 0.0;
    for (var j = 0u; j < n; j++) {
        scale = max(scale, abs(factors[o + j * n + j]));
    }
    for (var j = 0u; j < n; j++) {
        var pivot = factors[o + j * n + j];
        for (var c = 0u; c < j; c++) {
            pivot -= factors[o + j * n + c] * factors[o + j * n + c];
        }
        if !(pivot > PIVOT_MIN * scale && scale > 0.0) {
            factors[o] = 0.0; // not positive definite: its robots keep their own blocks
            return;
        }
        let l = sqrt(pivot);
        factors[o + j * n + j] = l;
        for (var i = j + 1u; i < n; i++) {
            var sum = factors[o + i * n + j];
            for (var c = 0u; c < j; c++) {
                sum -= factors[o + i * n + c] * factors[o + j * n + c];
            }
            factors[o + i * n + j] = sum / l;
        }
    }
}

// Z = P⁻¹ R over the factored groups of two or more robots that thread t holds.
fn precondition_groups(b: u32, t: u32) {
    let rows = state_len();
    for (var g = t; g < params.groups; g += WORKGROUP) {
        let start = grouping[g];
        let end = grouping[g + 1u];
        let o = factor_base(b, g);
        if end - start < 2u || factors[o] == 0.0 {
            continue;
        }
        let d = params.dim;
        let n = (end - start) * d;
        // L y = r, then Lᵀ x = y.
        var x: array<real, GROUP_MAX * 3u>;
        for (var i = 0u; i < n; i++) {
            var sum = vectors[R * rows + soa(params, i % d, b, start + i / d)];
            for (var c = 0u; c < i; c++) {
                sum -= factors[o + i * n + c] * x[c];
            }
            x[i] = sum / factors[o + i * n + i];
        }
        for (var step = 0u; step < n; step++) {
            let i = n - 1u - step;
            var sum = x[i];
            for (var c = i + 1u; c < n; c++) {
                sum -= factors[o + c * n + i] * x[c];
            }
            x[i] = sum / factors[o + i * n + i];
        }
        for (var i = 0u; i < n; i++) {
            vectors[Z * rows + soa(params, i % d, b, start + i / d)] = x[i];
        }
    }
}

// After the robots' own-block z: the groups' z, and the thread's share of rᵀz from them.
fn precondition(b: u32, t: u32, own: real) -> real {
    if params.groups == params.robots {
        return own; // no group of two or more
    }
    storageBarrier();
    precondition_groups(b, t);
    storageBarrier();
    var rz: real = 0.0;
    for (var i = t; i < params.robots; i += WORKGROUP) {
        rz += dot(vector(R, b, i), vector(Z, b, i));
    }
    return rz;
}

// Starts copy b's solve of M y = rhs (the RHS vector) into `accelerations`: y = 0, r = rhs,
// p = z = P⁻¹ r. Every thread returns the same state, 0 rounds in.
fn pcg_begin(b: u32, t: u32) -> CgScalars {
    let n = params.robots;
    var local = vec2<real>(0.0);
    for (var i = t; i < n; i += WORKGROUP) {
        let k = b * n + i;
        let f = vector(RHS, b, i);
        let z = solve_block(robot_metric(k), f, params.dim);
        if z.w == 0.0 {
            atomicOr(&singular[k / 32u], 1u << (k % 32u)); // the robot's own block is not positive definite
        }
        set_iterate(b, i, vec3<real>(0.0));
        set_vector(R, b, i, f);
        set_vector(Z, b, i, z.xyz);
        local = local + vec2<real>(dot(f, z.xyz), dot(f, f));
    }
    local.x = precondition(b, t, local.x);
    storageBarrier();
    for (var i = t; i < n; i += WORKGROUP) {
        set_vector(P, b, i, vector(Z, b, i));
    }
    storageBarrier();
    let start = workgroup_sum(t, local);
    var s: CgScalars;
    s.rz = start.x;
    s.rr = start.y;
    s.ff = start.y;
    s.converged = select(0u, 1u, start.y <= params.cg_tolerance * params.cg_tolerance * start.y);
    return s;
}

// Whether copy b's solve `s` has ended: converged, or out of rounds (the same for every thread).
fn pcg_done(t: u32, s: CgScalars) -> bool {
    if t == 0u {
        stop = select(0u, 1u, s.converged == 1u || s.iterations >= params.cg_max_rounds);
    }
    return workgroupUniformLoad(&stop) == 1u;
}

// One round of copy b's solve `s`; its coefficients go to the condition estimate when `record`
// is set.
fn pcg_round(b: u32, t: u32, state: CgScalars, record: bool) -> CgScalars {
    let n = params.robots;
    var s = state;
    // q = M p, and pᵀq.
    var local = vec2<real>(0.0);
    for (var i = t; i < n; i += WORKGROUP) {
        let q = metric_times_p(b, i);
        set_vector(Q, b, i, q);
        local = local + vec2<real>(dot(vector(P, b, i), q), 0.0);
    }
    storageBarrier();
    s.pq = workgroup_sum(t, local).x;
    s.alpha = select(s.rz / s.pq, 0.0, s.pq <= 0.0);
    // y += α p, r −= α q, z = P⁻¹ r, and rᵀz, |r|².
    local = vec2<real>(0.0);
    for (var i = t; i < n; i += WORKGROUP) {
        let k = b * n + i;
        set_iterate(b, i, iterate(b, i) + vector(P, b, i) * s.alpha);
        let r = vector(R, b, i) - vector(Q, b, i) * s.alpha;
        let z = solve_block(robot_metric(k), r, params.dim).xyz;
        set_vector(R, b, i, r);
        set_vector(Z, b, i, z);
        local = local + vec2<real>(dot(r, z), dot(r, r));
    }
    local.x = precondition(b, t, local.x);
    storageBarrier();
    let sums = workgroup_sum(t, local);
    s.iterations = s.iterations + 1u;
    s.beta = select(sums.x / s.rz, 0.0, s.rz == 0.0);
    if record && t == 0u && s.iterations <= LANCZOS_ROUNDS {
        coefficients[b * LANCZOS_ROUNDS + s.iterations - 1u] = vec2<real>(s.alpha, s.beta);
    }
    s.rz = sums.x;
    s.rr = sums.y;
    s.converged = select(0u, 1u, sums.y <= params.cg_tolerance * params.cg_tolerance * s.ff);
    // p = z + β p.
    for (var i = t; i < n; i += WORKGROUP) {
        set_vector(P, b, i, vector(Z, b, i) + vector(P, b, i) * s.beta);
    }
    storageBarrier();
    return s;
}

// Records copy b's solve `s`, whose answer is in `accelerations` with relative residual
// `residual` and condition estimate `condition`: that, its robot with the largest
// acceleration, and the worst solve since the run was configured (the largest error bound
// κ̂ · max(ρ, ε)).
fn finish(b: u32, t: u32, solve: CgScalars, residual: real, condition: real) {
    var s = solve;
    var best = vec2<real>(0.0);
    for (var i = t; i < params.robots; i += WORKGROUP) {
        let a = iterate(b, i);
        if dot(a, a) > best.x {
            best = vec2<real>(dot(a, a), real(i));
        }
    }
    best = workgroup_argmax(t, best);
    if t == 0u {
        s.condition = condition;
        s.robot = u32(best.y);
        let old = scalars[b];
        let trusted = s.converged == 1u && finite(residual) && s.condition < REAL_MAX;
        let bound = select(REAL_MAX, min(s.condition * max(residual, params.epsilon), REAL_MAX), trusted);
        s.rounds = max(old.rounds, s.iterations);
        s.worst_bound = old.worst_bound;
        s.worst_residual = old.worst_residual;
        s.worst_condition = old.worst_condition;
        s.worst_robot = old.worst_robot;
        s.worst_converged = old.worst_converged;
        if bound > old.worst_bound {
            s.worst_bound = bound;
            s.worst_residual = residual;
            s.worst_condition = s.condition;
            s.worst_robot = s.robot;
            s.worst_converged = s.converged;
        }
        scalars[b] = s;
    }
}

// A solve spans dispatches: each form starts one (`begin`, `correction_begin`), each `rounds`
// dispatch runs at most params.cg_rounds_per_dispatch rounds from where the last one stopped
// (its state in `vectors`, `accelerations` and `scalars`) and returns at once after the solve
// has ended. Drivers may bound the work of one invocation (llvmpipe stops it after 65,535
// loop iterations): the host sizes the rounds per dispatch to stay well within that.

// The copy a workgroup solves, or none past the batch.
fn copy_of(wg: vec3<u32>, groups: vec3<u32>) -> u32 {
    return wg.y * groups.x + wg.x;
}

// Keeps a solve's progress between dispatches (not the worst solve since configure).
fn save(b: u32, s: CgScalars) {
    scalars[b].rz = s.rz;
    scalars[b].pq = s.pq;
    scalars[b].alpha = s.alpha;
    scalars[b].beta = s.beta;
    scalars[b].rr = s.rr;
    scalars[b].ff = s.ff;
    scalars[b].iterations = s.iterations;
    scalars[b].converged = s.converged;
}

@compute @workgroup_size(64)
fn rounds(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = copy_of(wg, groups);
    if b >= params.batch {
        return;
    }
    var s = scalars[b];
    for (var k = 0u; k < params.cg_rounds_per_dispatch; k++) {
        if pcg_done(t, s) {
            break;
        }
        s = pcg_round(b, t, s, true);
    }
    if t == 0u {
        save(b, s);
    }
}

