// Stage 3, centralized, where the adapter has float64 (SPEC §4.2): mixed-precision iterative
// refinement. The answer x and the residual r = f − M x are kept in f64 (M's f32 entries
// widened); each correction M δ = r is solved by the f32 PCG of cg.wgsl on r scaled to unit
// size; at most params.refinements corrections, stopping once |r| ≤ 1e-12 |f| or when a
// correction no longer shrinks |r| fourfold. CPU twin: src/batch/cpu/cg.rs.

@group(0) @binding(11) var<storage, read_write> refined: array<f64>; // x, r: [2][d][B][N]

const X64: u32 = 0u;
const R64: u32 = 1u;
const REFINED_TOLERANCE: f64 = 1e-12;

// The f64 twins of cg.wgsl's vector and set_vector (WGSL has no generics).
fn wide(which: u32, b: u32, i: u32) -> vec3<f64> {
    let o = which * state_len();
    var v = vec3<f64>(refined[o + soa(params, 0u, b, i)], refined[o + soa(params, 1u, b, i)], 0.0);
    if params.dim == 3u {
        v.z = refined[o + soa(params, 2u, b, i)];
    }
    return v;
}

fn set_wide(which: u32, b: u32, i: u32, v: vec3<f64>) {
    let o = which * state_len();
    refined[o + soa(params, 0u, b, i)] = v.x;
    refined[o + soa(params, 1u, b, i)] = v.y;
    if params.dim == 3u {
        refined[o + soa(params, 2u, b, i)] = v.z;
    }
}

// Robot i's row of M x in f64 (the twin of metric_times_p, widened; WGSL has no generics).
fn metric_times_x64(b: u32, i: u32) -> vec3<f64> {
    let m = own_block(b * params.robots + i);
    let x = wide(X64, b, i);
    var q = vec3<f64>(
        f64(m[0]) * x.x + f64(m[1]) * x.y + f64(m[2]) * x.z,
        f64(m[1]) * x.x + f64(m[3]) * x.y + f64(m[4]) * x.z,
        f64(m[2]) * x.x + f64(m[4]) * x.y + f64(m[5]) * x.z,
    );
    for (var e = offsets[i]; e < offsets[i + 1u]; e++) {
        let entry = entries[e];
        if (entry & ENTRY_UNARY) != 0u {
            continue;
        }
        let p = entry / 2u;
        let leaf = pairs[p];
        let other = select(leaf.i, leaf.j, entry % 2u == 0u);
        let o = (b * params.pairs + p) * SLOT;
        let nn = vec3<f64>(f64(slots[o + 9u]), f64(slots[o + 10u]), f64(slots[o + 11u]));
        q = q - nn * (f64(slots[o + 6u]) * dot(nn, wide(X64, b, other)));
    }
    return q;
}

var<workgroup> wide_partial: array<f64, 64>;

// The sum over the workgroup of each thread's `value` in f64, in a fixed tree order.
fn workgroup_sum_wide(t: u32, value: f64) -> f64 {
    wide_partial[t] = value;
    workgroupBarrier();
    for (var stride = WORKGROUP / 2u; stride > 0u; stride = stride / 2u) {
        if t < stride {
            wide_partial[t] = wide_partial[t] + wide_partial[t + stride];
        }
        workgroupBarrier();
    }
    let sum = wide_partial[0];
    workgroupBarrier();
    return sum;
}

@compute @workgroup_size(64)
fn main(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = wg.y * groups.x + wg.x;
    if b >= params.batch {
        return;
    }
    let n = params.robots;
    var local: f64 = 0.0;
    for (var i = t; i < n; i += WORKGROUP) {
        let f = vec3<f64>(force(b, i));
        set_wide(X64, b, i, vec3<f64>(0.0));
        set_wide(R64, b, i, f);
        local += dot(f, f);
    }
    storageBarrier();
    let ff = workgroup_sum_wide(t, local);
    var rr = ff;
    var total: CgScalars;
    var recorded = 0u;
    for (var k = 0u; k < params.refinements; k++) {
        // The first correction runs even for f = 0: it flags robots whose block is singular.
        if t == 0u {
            stop = select(0u, 1u, k > 0u && rr == 0.0);
        }
        if workgroupUniformLoad(&stop) == 1u {
            break;
        }
        let scale = select(f64(1.0), sqrt(rr), rr > 0.0);
        for (var i = t; i < n; i += WORKGROUP) {
            set_vector(RHS, b, i, vec3<real>(wide(R64, b, i) / scale));
        }
        storageBarrier();
        let s = pcg(b, t, k == 0u);
        if k == 0u {
            total = s;
            recorded = s.iterations;
        } else {
            total.iterations += s.iterations;
        }
        for (var i = t; i < n; i += WORKGROUP) {
            set_wide(X64, b, i, wide(X64, b, i) + vec3<f64>(iterate(b, i)) * scale);
        }
        storageBarrier();
        local = 0.0;
        for (var i = t; i < n; i += WORKGROUP) {
            let r = vec3<f64>(force(b, i)) - metric_times_x64(b, i);
            set_wide(R64, b, i, r);
            local += dot(r, r);
        }
        storageBarrier();
        let next = workgroup_sum_wide(t, local);
        let shrunk = next < 0.25 * rr;
        rr = next;
        if t == 0u {
            stop = select(0u, 1u, !shrunk || rr <= REFINED_TOLERANCE * REFINED_TOLERANCE * ff);
        }
        if workgroupUniformLoad(&stop) == 1u {
            break;
        }
    }
    for (var i = t; i < n; i += WORKGROUP) {
        set_iterate(b, i, vec3<real>(wide(X64, b, i)));
    }
    storageBarrier();
    let tolerance = max(f64(params.cg_tolerance), REFINED_TOLERANCE);
    total.converged = select(0u, 1u, rr <= tolerance * tolerance * ff);
    finish(b, t, total, real(sqrt(rr / max(ff, f64(REAL_MIN_POSITIVE)))), recorded);
}
