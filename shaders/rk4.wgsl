// Stage 4 with RK4 (SPEC §6): the step's start and the stages' weighted sums, with the
// optional limits; integrate.wgsl has semi-implicit Euler and the goals' advance. The host
// strings a step together as [rk4_begin, (evaluate, reduce, resolve, rk4_k1..k3 |
// rk4_finish) × 4, goals…]. CPU twin: src/batch/cpu/integrate.rs.
#import step_state
#import drive

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read_write> clock: Clock;
@group(0) @binding(2) var<storage, read_write> positions: array<real>;
@group(0) @binding(3) var<storage, read_write> velocities: array<real>;
@group(0) @binding(4) var<storage, read> accelerations: array<real>;
@group(0) @binding(5) var<storage, read_write> start: array<real>;  // x0 then v0, [2][d][B][N]
@group(0) @binding(6) var<storage, read_write> sums: array<real>;   // Σ w k for x then v
@group(0) @binding(7) var<storage, read_write> limited: array<atomic<u32>>; // a bit per robot
@group(0) @binding(8) var<storage, read> kinds: array<real>; // headed.wgsl
@group(0) @binding(9) var<storage, read_write> headings: array<real>;
@group(0) @binding(10) var<storage, read_write> turns: array<real>; // drive.wgsl

fn state_len() -> u32 {
    return params.dim * params.batch * params.robots;
}

// Robot k's vector in the step's start (`which` 3) or sums (4), in the [d][B][N] region at
// `base` (0: positions, state_len(): velocities).
fn read_kept(which: u32, base: u32, k: u32) -> vec3<real> {
    var v = vec3<real>(0.0);
    let b = k / params.robots;
    let r = k % params.robots;
    for (var c = 0u; c < params.dim; c++) {
        let i = soa(params, c, b, r);
        switch which {
            case 3u: { v[c] = start[base + i]; }
            default: { v[c] = sums[base + i]; }
        }
    }
    return v;
}

fn write_kept(which: u32, base: u32, k: u32, v: vec3<real>) {
    let b = k / params.robots;
    let r = k % params.robots;
    for (var c = 0u; c < params.dim; c++) {
        let i = soa(params, c, b, r);
        switch which {
            case 3u: { start[base + i] = v[c]; }
            default: { sums[base + i] = v[c]; }
        }
    }
}

@compute @workgroup_size(64)
fn rk4_begin(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = robot_of(id, groups);
    if k >= params.batch * params.robots {
        return;
    }
    write_kept(3u, 0u, k, read_state(0u, k));
    write_kept(3u, state_len(), k, read_state(1u, k));
    write_kept(4u, 0u, k, vec3<real>(0.0));
    write_kept(4u, state_len(), k, vec3<real>(0.0));
    if kind_of(k % params.robots) == KIND_LOOK_AHEAD {
        turns[4u * k] = headings[3u * k];
        turns[4u * k + 1u] = headings[3u * k + 2u];
        turns[4u * k + 2u] = 0.0;
        turns[4u * k + 3u] = 0.0;
    }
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
    let v = read_state(1u, k);
    let a = acceleration(k);
    if kind_of(k % params.robots) == KIND_LOOK_AHEAD {
        // (θ, ω) as (x, v): the sums gain weight × (ω, θ̈), the state moves to start + h (ω, θ̈).
        let rate = turn_rates(k, v, a);
        let h = next * params.dt;
        turns[4u * k + 2u] = turns[4u * k + 2u] + rate.x * weight;
        turns[4u * k + 3u] = turns[4u * k + 3u] + rate.y * weight;
        headings[3u * k] = turns[4u * k] + rate.x * h;
        headings[3u * k + 2u] = turns[4u * k + 1u] + rate.y * h;
    }
    write_kept(4u, 0u, k, read_kept(4u, 0u, k) + v * weight);
    write_kept(4u, n, k, read_kept(4u, n, k) + a * weight);
    write_state(0u, k, read_kept(3u, 0u, k) + v * (next * params.dt));
    write_state(1u, k, read_kept(3u, n, k) + a * (next * params.dt));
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
    let a = acceleration(k);
    if kind_of(k % params.robots) == KIND_LOOK_AHEAD {
        let rate = turn_rates(k, read_state(1u, k), a);
        headings[3u * k] = turns[4u * k] + (turns[4u * k + 2u] + rate.x) * sixth;
        headings[3u * k + 2u] = turns[4u * k + 1u] + (turns[4u * k + 3u] + rate.y) * sixth;
    }
    let x = read_kept(3u, 0u, k) + (read_kept(4u, 0u, k) + read_state(1u, k)) * sixth;
    let v = read_kept(3u, n, k) + (read_kept(4u, n, k) + a) * sixth;
    write_state(0u, k, x);
    write_state(1u, k, clip(v, params.max_speed, k));
    end_headings(k, read_kept(3u, 0u, k));
}
