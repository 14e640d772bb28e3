// A robot's state in the integration's stages (integrate.wgsl, rk4.wgsl), which both bind
// `params`, `positions`, `velocities`, `accelerations` and `limited`: robot k's position,
// velocity or acceleration (`which` 0, 1 or 2) in the [d][B][N] buffers, and the optional
// limits, which raise the robot's flag where they clip.

fn robot_of(id: vec3<u32>, groups: vec3<u32>) -> u32 {
    return flat_index(id, groups);
}

fn read_state(which: u32, k: u32) -> vec3<real> {
    var v = vec3<real>(0.0);
    let b = k / params.robots;
    let r = k % params.robots;
    for (var c = 0u; c < params.dim; c++) {
        let i = soa(params, c, b, r);
        switch which {
            case 0u: { v[c] = positions[i]; }
            case 1u: { v[c] = velocities[i]; }
            default: { v[c] = accelerations[i]; }
        }
    }
    return v;
}

// Writes robot k's position (`which` 0) or velocity (1).
fn write_state(which: u32, k: u32, v: vec3<real>) {
    let b = k / params.robots;
    let r = k % params.robots;
    for (var c = 0u; c < params.dim; c++) {
        let i = soa(params, c, b, r);
        switch which {
            case 0u: { positions[i] = v[c]; }
            default: { velocities[i] = v[c]; }
        }
    }
}

// Scales v down to norm `limit` (0: no limit), raising the robot's flag when it clips.
fn clip(v: vec3<real>, limit: real, k: u32) -> vec3<real> {
    let norm = length(v);
    if limit > 0.0 && norm > limit {
        atomicOr(&limited[k / 32u], 1u << (k % 32u));
        return v * (limit / norm);
    }
    return v;
}

fn acceleration(k: u32) -> vec3<real> {
    return clip(read_state(2u, k), params.max_accel, k);
}
