// Stage 3, centralized, solving once in the pipeline's scalar (float64 pipelines, and float32
// ones where the adapter has no float64): M a = f per copy, in three entry points so that a
// long solve spans many dispatches (the functions are in cg.wgsl). `begin` starts it, each
// `rounds` dispatch runs at most params.cg_rounds_per_dispatch rounds from where the last one
// stopped (state in `vectors`, `accelerations` and `scalars`), and `end` records the result.
// Drivers may bound the work of one invocation (llvmpipe stops it after 65,535 loop
// iterations): the host sizes the rounds per dispatch to stay well within that.
// CPU twin: src/batch/cpu/cg.rs with one refinement.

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

@compute @workgroup_size(64)
fn end(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = copy_of(wg, groups);
    if b >= params.batch {
        return;
    }
    let s = scalars[b];
    finish(b, t, s, sqrt(s.rr / max(s.ff, REAL_MIN_POSITIVE)), s.iterations);
}
