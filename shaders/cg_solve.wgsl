// Stage 3, centralized, where the adapter has no float64: one f32 solve of M a = f per copy
// (the functions are in cg.wgsl). CPU twin: src/batch/cpu/cg.rs with one refinement.

@compute @workgroup_size(64)
fn main(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = wg.y * groups.x + wg.x;
    if b >= params.batch {
        return;
    }
    for (var i = t; i < params.robots; i += WORKGROUP) {
        set_vector(RHS, b, i, force(b, i));
    }
    storageBarrier();
    let s = pcg(b, t, true);
    finish(b, t, s, sqrt(s.rr / max(s.ff, REAL_MIN_POSITIVE)), s.iterations);
}
