// Stage 3 for centralized RMPflow (SPEC §4): the coupled root system M a = f of each copy,
// solved by preconditioned conjugate gradients. M is never formed: M p sums each robot's own
// block (from the reduction) and, over its CSR range, the pair couplings −μ n nᵀ p_other.
// The preconditioner is block-Jacobi (each robot's own block). Dot products are reduced per
// copy by one workgroup in a fixed tree order, so runs are bit-identical. A copy whose
// residual falls below params.cg_tolerance · |f| stops moving; the iterations are counted.
// CPU twin: src/batch/cg.rs.

struct CgScalars {
    rz: f32,
    pq: f32,
    alpha: f32,
    beta: f32,
    rr: f32,
    ff: f32,
    iterations: u32,
    converged: u32,
}


@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> pairs: array<PairLeaf>;
@group(0) @binding(2) var<storage, read> offsets: array<u32>;
@group(0) @binding(3) var<storage, read> entries: array<u32>;
@group(0) @binding(4) var<storage, read> slots: array<f32>;
@group(0) @binding(5) var<storage, read> rmps: array<f32>;
@group(0) @binding(6) var<storage, read_write> accelerations: array<f32>; // the iterate x
@group(0) @binding(7) var<storage, read_write> vectors: array<f32>;       // r, z, p, q: [4][d][B][N]
@group(0) @binding(8) var<storage, read_write> scalars: array<CgScalars>;
@group(0) @binding(9) var<storage, read_write> singular: array<u32>;

const R: u32 = 0u;
const Z: u32 = 1u;
const P: u32 = 2u;
const Q: u32 = 3u;

fn state_len() -> u32 {
    return params.dim * params.batch * params.robots;
}

fn vector(which: u32, b: u32, i: u32) -> vec3<f32> {
    var v = vec3<f32>(0.0);
    for (var c = 0u; c < params.dim; c++) {
        v[c] = vectors[which * state_len() + soa(params, c, b, i)];
    }
    return v;
}

fn set_vector(which: u32, b: u32, i: u32, v: vec3<f32>) {
    for (var c = 0u; c < params.dim; c++) {
        vectors[which * state_len() + soa(params, c, b, i)] = v[c];
    }
}

fn iterate(b: u32, i: u32) -> vec3<f32> {
    var v = vec3<f32>(0.0);
    for (var c = 0u; c < params.dim; c++) {
        v[c] = accelerations[soa(params, c, b, i)];
    }
    return v;
}

fn own_block(k: u32) -> array<f32, 6> {
    let o = k * ROBOT_RMP;
    return array<f32, 6>(rmps[o + 3u], rmps[o + 4u], rmps[o + 5u], rmps[o + 6u], rmps[o + 7u], rmps[o + 8u]);
}

fn block_times(m: array<f32, 6>, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(m[0] * v.x + m[1] * v.y + m[2] * v.z, m[1] * v.x + m[3] * v.y + m[4] * v.z, m[2] * v.x + m[4] * v.y + m[5] * v.z);
}

fn robot(id: vec3<u32>, groups: vec3<u32>) -> u32 {
    return flat_index(id, groups);
}

@compute @workgroup_size(64)
fn cg_begin(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = robot(id, groups);
    if k >= params.batch * params.robots {
        return;
    }
    let b = k / params.robots;
    let i = k % params.robots;
    let o = k * ROBOT_RMP;
    let f = vec3<f32>(rmps[o], rmps[o + 1u], rmps[o + 2u]);
    let z = solve_block(own_block(k), f, params.dim);
    if z.w == 0.0 {
        singular[k] = 1u; // the robot's own block is not positive definite
    }
    for (var c = 0u; c < params.dim; c++) {
        accelerations[soa(params, c, b, i)] = 0.0;
    }
    set_vector(R, b, i, f);
    set_vector(Z, b, i, z.xyz);
    set_vector(P, b, i, z.xyz);
}

@compute @workgroup_size(64)
fn cg_matvec(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = robot(id, groups);
    if k >= params.batch * params.robots {
        return;
    }
    let b = k / params.robots;
    let i = k % params.robots;
    var q = block_times(own_block(k), vector(P, b, i));
    for (var e = offsets[i]; e < offsets[i + 1u]; e++) {
        let entry = entries[e];
        if (entry & ENTRY_UNARY) != 0u {
            continue;
        }
        let p = entry / 2u;
        let leaf = pairs[p];
        let other = select(leaf.i, leaf.j, entry % 2u == 0u);
        let o = (b * params.pairs + p) * SLOT;
        let mu = slots[o + 6u];
        let n = vec3<f32>(slots[o + 9u], slots[o + 10u], slots[o + 11u]);
        q = q - n * (mu * dot(n, vector(P, b, other)));
    }
    set_vector(Q, b, i, q);
}

var<workgroup> partial: array<vec2<f32>, 64>;

// Σ over copy b's robots of (u·v, w·w) for vectors u, v, w, reduced in a fixed tree order.
fn reduce_pair(b: u32, t: u32, u: u32, v: u32, w: u32) -> vec2<f32> {
    var sum = vec2<f32>(0.0);
    for (var i = t; i < params.robots; i += WORKGROUP) {
        let wi = vector(w, b, i);
        sum = sum + vec2<f32>(dot(vector(u, b, i), vector(v, b, i)), dot(wi, wi));
    }
    partial[t] = sum;
    workgroupBarrier();
    for (var stride = WORKGROUP / 2u; stride > 0u; stride = stride / 2u) {
        if t < stride {
            partial[t] = partial[t] + partial[t + stride];
        }
        workgroupBarrier();
    }
    return partial[0];
}

fn copy_of(workgroup: vec3<u32>, groups: vec3<u32>) -> u32 {
    return workgroup.y * groups.x + workgroup.x;
}

@compute @workgroup_size(64)
fn cg_start_dots(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = copy_of(wg, groups);
    if b >= params.batch {
        return;
    }
    let sums = reduce_pair(b, t, R, Z, R);
    if t == 0u {
        var s: CgScalars;
        s.rz = sums.x;
        s.rr = sums.y;
        s.ff = sums.y;
        s.iterations = 0u;
        s.converged = select(0u, 1u, sums.y <= params.cg_tolerance * params.cg_tolerance * sums.y || sums.y == 0.0);
        scalars[b] = s;
    }
}

@compute @workgroup_size(64)
fn cg_alpha(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = copy_of(wg, groups);
    if b >= params.batch {
        return;
    }
    let sums = reduce_pair(b, t, P, Q, Q);
    if t == 0u {
        var s = scalars[b];
        s.pq = sums.x;
        s.alpha = select(s.rz / sums.x, 0.0, s.converged == 1u || sums.x <= 0.0);
        scalars[b] = s;
    }
}

@compute @workgroup_size(64)
fn cg_update(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = robot(id, groups);
    if k >= params.batch * params.robots {
        return;
    }
    let b = k / params.robots;
    let i = k % params.robots;
    let alpha = scalars[b].alpha;
    let x = iterate(b, i) + vector(P, b, i) * alpha;
    for (var c = 0u; c < params.dim; c++) {
        accelerations[soa(params, c, b, i)] = x[c];
    }
    let r = vector(R, b, i) - vector(Q, b, i) * alpha;
    set_vector(R, b, i, r);
    set_vector(Z, b, i, solve_block(own_block(k), r, params.dim).xyz);
}

@compute @workgroup_size(64)
fn cg_beta(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = copy_of(wg, groups);
    if b >= params.batch {
        return;
    }
    let sums = reduce_pair(b, t, R, Z, R);
    if t == 0u {
        var s = scalars[b];
        if s.converged == 0u {
            s.iterations = s.iterations + 1u;
            s.beta = select(sums.x / s.rz, 0.0, s.rz == 0.0);
            s.rz = sums.x;
            s.rr = sums.y;
            s.converged = select(0u, 1u, sums.y <= params.cg_tolerance * params.cg_tolerance * s.ff);
        } else {
            s.beta = 0.0;
        }
        scalars[b] = s;
    }
}

@compute @workgroup_size(64)
fn cg_direction(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = robot(id, groups);
    if k >= params.batch * params.robots {
        return;
    }
    let b = k / params.robots;
    let i = k % params.robots;
    set_vector(P, b, i, vector(Z, b, i) + vector(P, b, i) * scalars[b].beta);
}
