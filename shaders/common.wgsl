// Definitions shared by every stage; prepended to each shader when it is compiled.
// Twins: `Params`, `PairLeaf`, `UnaryLeaf` in src/batch/layout.rs; slot and RMP strides too.

struct Params {
    robots: u32,
    batch: u32,
    dim: u32,
    pairs: u32,
    unaries: u32,
    framework: u32, // 0 centralized, 1 decentralized
    integrator: u32, // 0 semi-implicit Euler, 1 RK4
    pad0: u32,
    time: f32,      // time at step 0 of this run
    dt: f32,
    max_speed: f32, // 0: no limit
    max_accel: f32, // 0: no limit
}

// Where the device is in its run: steps taken and the RK4 stage's fraction of a step.
struct Clock {
    step: u32,
    fraction: f32,
}

fn clock_time(params: Params, clock: Clock) -> f32 {
    return params.time + (f32(clock.step) + clock.fraction) * params.dt;
}

const SLOT: u32 = 12u;       // f_a (3), f_b (3), mu_a, mu_b, lambda, n (3)
const ROBOT_RMP: u32 = 12u;  // f (3), M xx xy xz yy yz zz, 3 unused
const ENTRY_UNARY: u32 = 0x80000000u;
const RHO_MIN: f32 = 1e-9;
const COLLISION_Z_MIN: f32 = 0.01;
const WORKGROUP: u32 = 64u;

// Component k of robot r in copy b of a [d][B][N] structure-of-arrays buffer.
fn soa(params: Params, k: u32, b: u32, r: u32) -> u32 {
    return (k * params.batch + b) * params.robots + r;
}

// The thread's index in a dispatch laid out as rows of `groups.x` workgroups (so that more
// than 65,535 workgroups fit).
fn flat_index(id: vec3<u32>, groups: vec3<u32>) -> u32 {
    return id.y * groups.x * WORKGROUP + id.x;
}

struct UnaryLeaf {
    robot: u32,
    kind: u32, // 0 goal RMPa, 1 goal RMPb, 2 damper, 3 obstacle
    goal: u32, // 0 fixed, 1 circle, 2 cycle
    cycle_start: u32,
    cycle_len: u32,
    group: u32, // goals of one group advance together; 0xffffffff: alone
    pad0: u32,
    pad1: u32,
    w_u: f32,
    w_l: f32,
    sigma: f32,
    beta: f32,
    alpha: f32,
    eta: f32,
    c: f32,
    epsilon: f32,
    cx: f32,
    cy: f32,
    cz: f32,
    radius: f32,
    omega: f32,
    phase: f32,
    tolerance: f32,
    pad3: f32,
}
