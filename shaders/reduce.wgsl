// Stage 2: each robot of each copy sums the slots of its leaves over its CSR range, in the
// fixed order of the range (no atomics: repeated runs are bit-identical).
// CPU twin: src/batch/reduce.rs.

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> offsets: array<u32>;
@group(0) @binding(2) var<storage, read> entries: array<u32>;
@group(0) @binding(3) var<storage, read> slots: array<real>;
@group(0) @binding(4) var<storage, read_write> rmps: array<real>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = flat_index(id, groups);
    if k >= params.batch * params.robots {
        return;
    }
    let b = k / params.robots;
    let i = k % params.robots;
    var f = vec3<real>(0.0);
    // M as xx, xy, xz, yy, yz, zz.
    var m = array<real, 6>(0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for (var e = offsets[i]; e < offsets[i + 1u]; e++) {
        let entry = entries[e];
        var slot: u32;
        var end: u32;
        if (entry & ENTRY_UNARY) != 0u {
            slot = params.batch * params.pairs + b * params.unaries + (entry & ~ENTRY_UNARY);
            end = 0u;
        } else {
            slot = b * params.pairs + entry / 2u;
            end = entry % 2u;
        }
        let o = slot * SLOT;
        f = f + vec3<real>(slots[o + 3u * end], slots[o + 3u * end + 1u], slots[o + 3u * end + 2u]);
        let mu = slots[o + 6u + end];
        let lambda = slots[o + 8u];
        let n = vec3<real>(slots[o + 9u], slots[o + 10u], slots[o + 11u]);
        m = plus_pullback(m, mu, n, lambda);
    }
    let o = k * ROBOT_RMP;
    for (var c = 0u; c < 3u; c++) {
        rmps[o + c] = f[c];
    }
    for (var c = 0u; c < 6u; c++) {
        rmps[o + 3u + c] = m[c];
    }
}
