// Stage 3, centralized, for float32 pipelines (SPEC §4.1): mixed-precision iterative
// refinement. The answer x and the residual r = f − M x are kept in the wide scalar (f64 where
// the adapter has it, else double-single: wide_f64.wgsl, wide_ds.wgsl), M's f32 entries
// widened; each correction M δ = r is solved by the f32 PCG of cg.wgsl on r scaled to unit
// size; at most params.refinements corrections, stopping once |r| ≤ 1e-12 |f| or when a
// correction no longer shrinks |r| fourfold. Dispatches: `refine_begin`, then per correction
// `correction_begin`, `rounds` (cg.wgsl) as often as it takes and `correction_end`, then
// `refine_end`. CPU twin: src/batch/cpu/cg.rs.
#import cg
#import neighbour_term
#import rmp
#import robot_state

@group(0) @binding(19) var<storage, read_write> refined: array<wide>; // x, r: [2][d][B][N]
@group(0) @binding(20) var<storage, read_write> refinement: array<Refinement>; // [B]

// Where a copy's refinement is between dispatches.
struct Refinement {
    ff: wide,         // |f|²
    rr: wide,         // |r|²
    scale: wide,      // |r| when the current correction began
    condition: wide,  // the largest of the corrections' condition estimates
    corrections: u32, // corrections begun
    stopped: u32,     // 1 once no further correction runs
    iterations: u32,  // PCG rounds of all corrections
    pad: u32,
}

// A 1 the shader compiler cannot see (for the double-single arithmetic of wide_ds.wgsl).
fn runtime_one() -> f32 {
    return f32(params.one);
}

const X: u32 = 0u;
const RESIDUAL: u32 = 1u;
const REFINED_TOLERANCE: real = 1e-12;

// A d-vector of wide scalars (z unused in 2-D).
struct Wide3 {
    x: wide,
    y: wide,
    z: wide,
}

fn wide_vector(which: u32, b: u32, i: u32) -> Wide3 {
    let o = which * state_len();
    var v = Wide3(refined[o + soa(params, 0u, b, i)], refined[o + soa(params, 1u, b, i)], wide_of(0.0));
    if params.dim == 3u {
        v.z = refined[o + soa(params, 2u, b, i)];
    }
    return v;
}

fn set_wide_vector(which: u32, b: u32, i: u32, v: Wide3) {
    let o = which * state_len();
    refined[o + soa(params, 0u, b, i)] = v.x;
    refined[o + soa(params, 1u, b, i)] = v.y;
    if params.dim == 3u {
        refined[o + soa(params, 2u, b, i)] = v.z;
    }
}

fn widen(v: vec3<real>) -> Wide3 {
    return Wide3(wide_of(v.x), wide_of(v.y), wide_of(v.z));
}

fn narrow3(v: Wide3) -> vec3<real> {
    return vec3<real>(narrow(v.x), narrow(v.y), narrow(v.z));
}

// Σ_k a_k b_k, one factor f32.
fn wide_dot(a: vec3<real>, b: Wide3) -> wide {
    return wide_add(wide_add(wide_mul(wide_of(a.x), b.x), wide_mul(wide_of(a.y), b.y)), wide_mul(wide_of(a.z), b.z));
}

fn wide_norm2(a: Wide3) -> wide {
    return wide_add(wide_add(wide_mul(a.x, a.x), wide_mul(a.y, a.y)), wide_mul(a.z, a.z));
}

// Robot i's row of f − M x in the wide scalar (the twin of metric_times_p, widened).
fn residual_of(b: u32, i: u32) -> Wide3 {
    let m = robot_metric(b * params.robots + i);
    let x = wide_vector(X, b, i);
    let f = force(b, i);
    var r = Wide3(
        wide_sub(wide_of(f.x), wide_dot(vec3<real>(m[0], m[1], m[2]), x)),
        wide_sub(wide_of(f.y), wide_dot(vec3<real>(m[1], m[3], m[4]), x)),
        wide_sub(wide_of(f.z), wide_dot(vec3<real>(m[2], m[4], m[5]), x)),
    );
    for (var e = offsets[i]; e < offsets[i + 1u]; e++) {
        let c = coupling(b, entries[e]);
        if c.other != NO_ROBOT {
            r = plus_coupling(r, c, b);
        }
    }
    if params.neighbours == 1u {
        let near = neighbourhood(b, i, robot_state(true, b, i), robot_state(false, b, i));
        for (var e = 0u; e < near.count; e++) {
            r = plus_coupling(r, neighbour_coupling(near, b, i, e), b);
        }
    }
    // A held coordinate's row of the restricted system is zero (metric_times_p's).
    switch held_coordinate(i) {
        case 0u: { r.x = wide_of(0.0); }
        case 1u: { r.y = wide_of(0.0); }
        case 2u: { r.z = wide_of(0.0); }
        default: {}
    }
    return r;
}

// r + μ n nᵀ x_other in the wide scalar.
fn plus_coupling(r: Wide3, c: Coupling, b: u32) -> Wide3 {
    let t = wide_mul(wide_of(c.mu), wide_dot(c.n, wide_vector(X, b, c.other)));
    return Wide3(
        wide_add(r.x, wide_mul(wide_of(c.n.x), t)),
        wide_add(r.y, wide_mul(wide_of(c.n.y), t)),
        wide_add(r.z, wide_mul(wide_of(c.n.z), t)),
    );
}

var<workgroup> wide_partial: array<wide, 64>;

// The sum over the workgroup of each thread's `value`, in a fixed tree order.
fn workgroup_sum_wide(t: u32, value: wide) -> wide {
    wide_partial[t] = value;
    workgroupBarrier();
    for (var stride = WORKGROUP / 2u; stride > 0u; stride = stride / 2u) {
        if t < stride {
            wide_partial[t] = wide_add(wide_partial[t], wide_partial[t + stride]);
        }
        workgroupBarrier();
    }
    let sum = wide_partial[0];
    workgroupBarrier();
    return sum;
}

// Whether copy b's refinement has stopped (the same for every thread).
fn refinement_stopped(t: u32, b: u32) -> bool {
    if t == 0u {
        stop = refinement[b].stopped;
    }
    return workgroupUniformLoad(&stop) == 1u;
}

@compute @workgroup_size(64)
fn refine_begin(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = copy_of(wg, groups);
    if b >= params.batch {
        return;
    }
    var local = wide_of(0.0);
    for (var i = t; i < params.robots; i += WORKGROUP) {
        let f = widen(force(b, i));
        set_wide_vector(X, b, i, widen(vec3<real>(0.0)));
        set_wide_vector(RESIDUAL, b, i, f);
        local = wide_add(local, wide_norm2(f));
    }
    let ff = workgroup_sum_wide(t, local);
    if t == 0u {
        refinement[b] = Refinement(ff, ff, wide_of(1.0), wide_of(1.0), 0u, 0u, 0u, 0u);
    }
}

@compute @workgroup_size(64)
fn correction_begin(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = copy_of(wg, groups);
    if b >= params.batch {
        return;
    }
    // The first correction runs even for f = 0: it flags robots whose block is singular.
    if t == 0u {
        let state = refinement[b];
        if state.corrections > 0u && narrow(state.rr) == 0.0 {
            refinement[b].stopped = 1u;
        }
    }
    storageBarrier();
    if refinement_stopped(t, b) {
        if t == 0u {
            scalars[b].converged = 1u; // the rounds dispatches return at once
        }
        return;
    }
    let rr = refinement[b].rr;
    let scale = select(wide_of(1.0), wide_sqrt(rr), narrow(rr) > 0.0);
    for (var i = t; i < params.robots; i += WORKGROUP) {
        set_vector(RHS, b, i, narrow3(wide_vector(RESIDUAL, b, i)) / narrow(scale));
    }
    storageBarrier();
    let s = pcg_begin(b, t);
    workgroupBarrier();
    if t == 0u {
        save(b, s);
        refinement[b].scale = scale;
        refinement[b].corrections += 1u;
    }
}

@compute @workgroup_size(64)
fn correction_end(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = copy_of(wg, groups);
    if b >= params.batch || refinement_stopped(t, b) {
        return;
    }
    let scale = refinement[b].scale;
    for (var i = t; i < params.robots; i += WORKGROUP) {
        let x = wide_vector(X, b, i);
        let y = iterate(b, i);
        let step = Wide3(wide_mul(wide_of(y.x), scale), wide_mul(wide_of(y.y), scale), wide_mul(wide_of(y.z), scale));
        set_wide_vector(X, b, i, Wide3(wide_add(x.x, step.x), wide_add(x.y, step.y), wide_add(x.z, step.z)));
    }
    storageBarrier();
    var local = wide_of(0.0);
    for (var i = t; i < params.robots; i += WORKGROUP) {
        let r = residual_of(b, i);
        set_wide_vector(RESIDUAL, b, i, r);
        local = wide_add(local, wide_norm2(r));
    }
    let rr = workgroup_sum_wide(t, local);
    // Each correction's own estimate: later corrections' right-hand sides are the modes the
    // earlier ones left, which shows small eigenvalues the first (stopped at 1e-5) may not
    // have reached.
    let kappa = estimate(b, t, scalars[b].iterations);
    if t == 0u {
        let state = refinement[b];
        let pcg = scalars[b];
        let shrunk = narrow(rr) < 0.25 * narrow(state.rr);
        let met = narrow(rr) <= REFINED_TOLERANCE * REFINED_TOLERANCE * narrow(state.ff);
        refinement[b].rr = rr;
        refinement[b].iterations = state.iterations + pcg.iterations;
        refinement[b].condition = wide_of(max(narrow(state.condition), kappa));
        refinement[b].stopped = select(0u, 1u, !shrunk || met || state.corrections >= params.refinements);
    }
}

@compute @workgroup_size(64)
fn refine_end(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = copy_of(wg, groups);
    if b >= params.batch {
        return;
    }
    for (var i = t; i < params.robots; i += WORKGROUP) {
        set_iterate(b, i, narrow3(wide_vector(X, b, i)));
    }
    storageBarrier();
    let state = refinement[b];
    var s = scalars[b];
    s.iterations = state.iterations;
    let tolerance = max(params.cg_tolerance, REFINED_TOLERANCE);
    let relative = narrow(state.rr) / max(narrow(state.ff), REAL_MIN_POSITIVE);
    s.converged = select(0u, 1u, relative <= tolerance * tolerance);
    finish(b, t, s, sqrt(relative), narrow(state.condition));
}
