// Stage 3, centralized, solving once in the pipeline's scalar (float64 pipelines): M a = f per
// copy. `begin` starts PCG, `rounds` (cg.wgsl) continues it over as many dispatches as it
// takes, and `end` records the result. CPU twin: src/batch/cpu/cg.rs with one refinement.
#import cg

@compute @workgroup_size(64)
fn begin(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = copy_of(wg, groups);
    if b >= params.batch {
        return;
    }
    for (var i = t; i < params.robots; i += WORKGROUP) {
        set_vector(RHS, b, i, force(b, i));
    }
    storageBarrier();
    let s = pcg_begin(b, t);
    if t == 0u {
        save(b, s);
    }
}

@compute @workgroup_size(64)
fn end(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = copy_of(wg, groups);
    if b >= params.batch {
        return;
    }
    let s = scalars[b];
    finish(b, t, s, sqrt(s.rr / max(s.ff, REAL_MIN_POSITIVE)), estimate(b, t, s.iterations));
}
