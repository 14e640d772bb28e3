// Stage 3 (RMP-forest, SPEC §5): each robot solves its own d×d system M a = f by Cholesky.
// A robot with no metric (M_i = 0) does not accelerate (SPEC §3.2.1); any other metric that
// is not positive definite gives a = 0 and raises the robot's flag, which the
// host reports as a singular metric naming the robot (the CPU path's rule).
// CPU twin: src/batch/cpu/resolve.rs.
#import rmp

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> rmps: array<real>;
@group(0) @binding(2) var<storage, read_write> accelerations: array<real>;
@group(0) @binding(3) var<storage, read_write> singular: array<atomic<u32>>; // a bit per robot

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = flat_index(id, groups);
    if k >= params.batch * params.robots {
        return;
    }
    let solved = solve_block(robot_metric(k), robot_force(k), params.dim);
    for (var c = 0u; c < params.dim; c++) {
        accelerations[soa(params, c, k / params.robots, k % params.robots)] = solved[c];
    }
    if solved.w == 0.0 {
        atomicOr(&singular[k / 32u], 1u << (k % 32u)); // sticky: the host reports the robot afterwards
    }
}
