// Stage 4: semi-implicit Euler (SPEC §6) with the optional limits, and the cycling goals'
// advance after each step; RK4's kernels are rk4.wgsl's. The host strings the stages of a
// step together: Euler = [evaluate, reduce, resolve, euler, goals_arrived, goals_advance];
// RK4 = [rk4_begin, (evaluate, reduce, resolve, rk4_k1..k3 | rk4_finish) × 4, goals…].
// CPU twin: src/batch/cpu/integrate.rs.
#import step_state
#import unary
#import drive

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read_write> clock: Clock;
@group(0) @binding(2) var<storage, read_write> positions: array<real>;
@group(0) @binding(3) var<storage, read_write> velocities: array<real>;
@group(0) @binding(4) var<storage, read> accelerations: array<real>;
@group(0) @binding(5) var<storage, read_write> limited: array<atomic<u32>>; // a bit per robot
@group(0) @binding(6) var<storage, read> unaries: array<UnaryEntry>;
@group(0) @binding(7) var<storage, read> cycle_points: array<real>;
@group(0) @binding(8) var<storage, read_write> cycle_current: array<u32>;
@group(0) @binding(9) var<storage, read_write> arrived: array<u32>;
@group(0) @binding(10) var<storage, read_write> advances: array<u32>; // per cycling goal
@group(0) @binding(11) var<storage, read> unary_params: array<UnaryParams>;
@group(0) @binding(12) var<storage, read> unary_centers: array<real>; // [U][d]
@group(0) @binding(13) var<storage, read> kinds: array<real>; // headed.wgsl
@group(0) @binding(14) var<storage, read_write> headings: array<real>;

@compute @workgroup_size(64)
fn euler(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = robot_of(id, groups);
    if k == 0u {
        clock.step = clock.step + 1u;
    }
    if k >= params.batch * params.robots {
        return;
    }
    let x0 = read_state(0u, k);
    let v0 = read_state(1u, k);
    let a = acceleration(k);
    turn_euler(k, v0, a);
    let v = clip(v0 + a * params.dt, params.max_speed, k);
    write_state(1u, k, v);
    write_state(0u, k, x0 + v * params.dt);
    end_headings(k, x0);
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
    let x = read_state(0u, b * params.robots + u.e.robot);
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
