// Stage 4: integration (semi-implicit Euler and RK4, SPEC §6) with the optional limits, and
// the cycling goals' advance after each step. The host strings the stages of a step
// together: Euler = [evaluate, reduce, resolve, euler, goals_arrived, goals_advance];
// RK4 = [rk4_begin, (evaluate, reduce, resolve, rk4_k1..k3 | rk4_finish) × 4, goals…].
// CPU twin: src/batch/integrate.rs.
#import unary

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read_write> clock: Clock;
@group(0) @binding(2) var<storage, read_write> positions: array<real>;
@group(0) @binding(3) var<storage, read_write> velocities: array<real>;
@group(0) @binding(4) var<storage, read> accelerations: array<real>;
@group(0) @binding(5) var<storage, read_write> start: array<real>;  // x0 then v0, [2][d][B][N]
@group(0) @binding(6) var<storage, read_write> sums: array<real>;   // Σ w k for x then v
@group(0) @binding(7) var<storage, read_write> limited: array<atomic<u32>>; // a bit per robot
@group(0) @binding(8) var<storage, read> unaries: array<UnaryEntry>;
@group(0) @binding(9) var<storage, read> cycle_points: array<real>;
@group(0) @binding(10) var<storage, read_write> cycle_current: array<u32>;
@group(0) @binding(11) var<storage, read_write> arrived: array<u32>;
@group(0) @binding(12) var<storage, read_write> advances: array<u32>; // per cycling goal
@group(0) @binding(13) var<storage, read> unary_params: array<UnaryParams>;
@group(0) @binding(14) var<storage, read> unary_centers: array<real>; // [U][d]

fn robot_of(id: vec3<u32>, groups: vec3<u32>) -> u32 {
    return flat_index(id, groups);
}

fn state_len() -> u32 {
    return params.dim * params.batch * params.robots;
}

// Robot k's vector in a [d][B][N] buffer region starting at `base`.
fn read_vec(which: u32, base: u32, k: u32) -> vec3<real> {
    var v = vec3<real>(0.0);
    let b = k / params.robots;
    let r = k % params.robots;
    for (var c = 0u; c < params.dim; c++) {
        let i = soa(params, c, b, r);
        switch which {
            case 0u: { v[c] = positions[i]; }
            case 1u: { v[c] = velocities[i]; }
            case 2u: { v[c] = accelerations[i]; }
            case 3u: { v[c] = start[base + i]; }
            default: { v[c] = sums[base + i]; }
        }
    }
    return v;
}

fn write_vec(which: u32, base: u32, k: u32, v: vec3<real>) {
    let b = k / params.robots;
    let r = k % params.robots;
    for (var c = 0u; c < params.dim; c++) {
        let i = soa(params, c, b, r);
        switch which {
            case 0u: { positions[i] = v[c]; }
            case 1u: { velocities[i] = v[c]; }
            case 3u: { start[base + i] = v[c]; }
            default: { sums[base + i] = v[c]; }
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
    return clip(read_vec(2u, 0u, k), params.max_accel, k);
}

@compute @workgroup_size(64)
fn euler(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = robot_of(id, groups);
    if k == 0u {
        clock.step = clock.step + 1u;
    }
    if k >= params.batch * params.robots {
        return;
    }
    let v = clip(read_vec(1u, 0u, k) + acceleration(k) * params.dt, params.max_speed, k);
    write_vec(1u, 0u, k, v);
    write_vec(0u, 0u, k, read_vec(0u, 0u, k) + v * params.dt);
}

@compute @workgroup_size(64)
fn rk4_begin(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = robot_of(id, groups);
    if k >= params.batch * params.robots {
        return;
    }
    write_vec(3u, 0u, k, read_vec(0u, 0u, k));
    write_vec(3u, state_len(), k, read_vec(1u, 0u, k));
    write_vec(4u, 0u, k, vec3<real>(0.0));
    write_vec(4u, state_len(), k, vec3<real>(0.0));
}

// Adds weight × (v, a) of the stage just evaluated to the sums and moves the state to
// (x0 + next v, v0 + next a), the point of the next stage, `fraction` of a step on.
fn rk4_stage(id: vec3<u32>, groups: vec3<u32>, weight: real, next: real, fraction: real) {
    let k = robot_of(id, groups);
    if k == 0u {
        clock.fraction = f32(fraction);
    }
    if k >= params.batch * params.robots {
        return;
    }
    let n = state_len();
    let v = read_vec(1u, 0u, k);
    let a = acceleration(k);
    write_vec(4u, 0u, k, read_vec(4u, 0u, k) + v * weight);
    write_vec(4u, n, k, read_vec(4u, n, k) + a * weight);
    write_vec(0u, 0u, k, read_vec(3u, 0u, k) + v * (next * params.dt));
    write_vec(1u, 0u, k, read_vec(3u, n, k) + a * (next * params.dt));
}

@compute @workgroup_size(64)
fn rk4_k1(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    rk4_stage(id, groups, 1.0, 0.5, 0.5);
}

@compute @workgroup_size(64)
fn rk4_k2(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    rk4_stage(id, groups, 2.0, 0.5, 0.5);
}

@compute @workgroup_size(64)
fn rk4_k3(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    rk4_stage(id, groups, 2.0, 1.0, 1.0);
}

@compute @workgroup_size(64)
fn rk4_finish(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = robot_of(id, groups);
    if k == 0u {
        clock.step = clock.step + 1u;
        clock.fraction = 0.0;
    }
    if k >= params.batch * params.robots {
        return;
    }
    let n = state_len();
    let sixth = params.dt / 6.0;
    let x = read_vec(3u, 0u, k) + (read_vec(4u, 0u, k) + read_vec(1u, 0u, k)) * sixth;
    let v = read_vec(3u, n, k) + (read_vec(4u, n, k) + acceleration(k)) * sixth;
    write_vec(0u, 0u, k, x);
    write_vec(1u, 0u, k, clip(v, params.max_speed, k));
}

fn cycle_point(u: UnaryLeaf, b: u32, index: u32) -> vec3<real> {
    let p = u.p.cycle_start + cycle_current[b * params.unaries + index];
    var g = vec3<real>(cycle_points[3u * p], cycle_points[3u * p + 1u], cycle_points[3u * p + 2u]);
    if params.dim == 2u {
        g.z = 0.0;
    }
    return g;
}

// Whether each cycling goal's robot is within tolerance of its current point.
@compute @workgroup_size(64)
fn goals_arrived(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = flat_index(id, groups);
    if k >= params.batch * params.unaries {
        return;
    }
    let b = k / params.unaries;
    let u = unary_leaf(b, k % params.unaries);
    let x = read_vec(0u, 0u, b * params.robots + u.e.robot);
    arrived[k] = select(0u, 1u, u.p.goal == 2u && length(x - cycle_point(u, b, k % params.unaries)) <= u.p.tolerance);
}

// All goals of a group move to their next point once every one of them has arrived.
@compute @workgroup_size(64)
fn goals_advance(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = flat_index(id, groups);
    if k >= params.batch * params.unaries {
        return;
    }
    let b = k / params.unaries;
    let me = k % params.unaries;
    let u = unary_leaf(b, me);
    if u.p.goal != 2u || arrived[k] == 0u {
        return;
    }
    if u.p.group != 0xffffffffu {
        for (var other = 0u; other < params.unaries; other++) {
            let o = unary_leaf(b, other);
            if o.p.goal == 2u && o.p.group == u.p.group && arrived[b * params.unaries + other] == 0u {
                return;
            }
        }
    }
    cycle_current[k] = (cycle_current[k] + 1u) % u.p.cycle_len;
    advances[k] = advances[k] + 1u;
}
