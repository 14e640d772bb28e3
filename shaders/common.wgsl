// Definitions shared by every stage; prepended to each shader when it is compiled, after the
// scalar's prelude (real_f32.wgsl or real_f64.wgsl), which defines `real`.
// Twins: `Params`, `PairLeaf`, `UnaryEntry`, `UnaryParams`, `CgScalars` in src/batch/gpu/tables.rs; slot and
// RMP strides too. Scalars come before u32s so that neither width leaves padding.

struct Params {
    cg_tolerance: real, // centralized: relative residual at which CG stops
    time: real,      // time at step 0 of this run
    dt: real,
    max_speed: real, // 0: no limit
    max_accel: real, // 0: no limit
    one: real,       // 1, unknown to the compiler (cg_refine.wgsl's runtime_one)
    epsilon: real,   // the rounding of the evaluated root system (the error bound's ε)
    cutoff: real,    // the neighbour collision's cutoff r_c (SPEC §3.2.1), metres
    sensing: real,   // σ of the sensing noise (sensed.wgsl), metres; 0 for none
    sized_taper: real, // neighbour pairs that take r_i + r_j (neighbour_term.wgsl): their taper's width, metres; else 0
    robots: u32,
    batch: u32,
    dim: u32,
    pairs: u32,
    unaries: u32,
    framework: u32, // 0 centralized, 1 decentralized
    integrator: u32, // 0 semi-implicit Euler, 1 RK4
    cg_max_rounds: u32, // centralized: the most rounds of CG per solve
    monitor: u32, // 1: the Lyapunov monitor runs (energies at each step's start)
    refinements: u32, // centralized, float32 on float64 adapters: the most corrections per solve
    cg_rounds_per_dispatch: u32, // centralized: the most rounds one `rounds` dispatch runs
    groups: u32, // centralized: the preconditioner's groups of robots (cg.wgsl)
    neighbours: u32, // 1: a neighbour collision, its leaf at pairs[pairs] (neighbour_pairs.wgsl)
    capacity: u32,   // the room of each copy's neighbour lists, in entries
    leaf_copies: u32, // leaf tables: 1, shared by every copy, or B, one per copy
    seed_lo: u32,     // the sensing noise's seed
    seed_hi: u32,
    first_rollout: u32, // the rollout of copy 0
}

// The leaf table of copy b (pair_leaf.wgsl, unary.wgsl).
fn leaf_copy(params: Params, b: u32) -> u32 {
    return select(0u, b, params.leaf_copies > 1u);
}

// Where the device is in its run: steps taken and the RK4 stage's fraction of a step (0, ½
// or 1, exact in f32 whatever the scalar).
struct Clock {
    step: u32,
    fraction: f32,
}

fn clock_time(params: Params, clock: Clock) -> real {
    return params.time + (real(clock.step) + real(clock.fraction)) * params.dt;
}

// Whether an evaluation records the leaves' energies: the monitor on, at a step's start.
fn recording(params: Params, clock: Clock) -> bool {
    return params.monitor == 1u && clock.fraction == 0.0;
}

const SLOT: u32 = 12u;       // f_a (3), f_b (3), mu_a, mu_b, lambda, n (3)
const ENTRY_UNARY: u32 = 0x80000000u;
const NO_HELD: u32 = 0xffffffffu; // a robot that holds no coordinate (BatchLayout::held)

// Entry (u, v)'s place in a packed symmetric 3×3 block (xx, xy, xz, yy, yz, zz).
fn packed_index(u: u32, v: u32) -> u32 {
    var index = array<u32, 9>(0u, 1u, 2u, 1u, 3u, 4u, 2u, 4u, 5u);
    return index[3u * u + v];
}
const RHO_MIN: real = 1e-9;
const COLLISION_Z_MIN: real = 0.01;
// The anticipatory weight's shape (§3.2.4; twins: MISS, SIDE, LEAD_IN in src/leaves/anticipation.rs).
const ANTICIPATION_MISS: real = 2.0;
const ANTICIPATION_SIDE: real = 0.25;
const ANTICIPATION_LEAD_IN: real = 0.05;
const WORKGROUP: u32 = 64u;

// Floats of a robot RMP on the device: f, then M's upper triangle row by row (2-D: f.x, f.y,
// xx, xy, yy; 3-D: f, then xx, xy, xz, yy, yz, zz). Twin: `rmp_entries` in src/batch/gpu/mod.rs.
fn rmp_stride(params: Params) -> u32 {
    return select(9u, 5u, params.dim == 2u);
}

// Component k of robot r in copy b of a [d][B][N] structure-of-arrays buffer.
fn soa(params: Params, k: u32, b: u32, r: u32) -> u32 {
    return (k * params.batch + b) * params.robots + r;
}

// Workgroups of WORKGROUP robots one copy takes where no workgroup spans two copies.
fn robot_workgroups(params: Params) -> u32 {
    return (params.robots + WORKGROUP - 1u) / WORKGROUP;
}

// The threads a copy's metrics take in a workgroup (metrics.wgsl): its leaves or its robots,
// whichever are more, rounded up to a power of two, at most a workgroup; a workgroup holds
// WORKGROUP / lanes copies, so that small teams do not leave most threads idle. Twin:
// `copy_lanes` in src/batch/gpu/mod.rs.
fn copy_lanes(params: Params) -> u32 {
    let work = clamp(max(params.pairs + params.unaries, params.robots), 1u, WORKGROUP);
    return select(1u << (32u - countLeadingZeros(work - 1u)), 1u, work == 1u);
}

// The thread's index in a dispatch laid out as rows of `groups.x` workgroups (so that more
// than 65,535 workgroups fit).
fn flat_index(id: vec3<u32>, groups: vec3<u32>) -> u32 {
    return id.y * groups.x * WORKGROUP + id.x;
}

// Where a copy's conjugate gradients are (twin: CgScalars in src/batch/gpu/tables.rs).
struct CgScalars {
    rz: real,
    pq: real,
    alpha: real,
    beta: real,
    rr: real,
    ff: real,
    condition: real,
    worst_bound: real,
    worst_residual: real,
    worst_condition: real,
    iterations: u32,
    converged: u32,
    robot: u32,
    worst_robot: u32,
    worst_converged: u32,
    rounds: u32,
}

struct PairLeaf {
    i: u32,
    j: u32,
    kind: u32,   // 0 collision, 1 distance RMPa, 2 distance RMPb
    energy: u32, // RMPb: 0 linear, 1 squared
    scale: real,
    offset: real,
    c: real,
    alpha: real,
    eta: real,
    epsilon: real,
    closing: real,     // collision: the closing weight γ (§3.2.2)
    gyroscopic: real,  // collision: the gyroscopic weight κ (§3.2.3)
    length: real,
    taper_end: real,   // collision: z at the cutoff (SPEC §3.2.1)
    taper_width: real, // collision: the taper's width in z; 0 without a cutoff
    horizon: real,     // collision: the gyroscopic force's anticipation horizon T (§3.2.4); 0: none
    reach: real,       // collision: the anticipation's reach R, metres
    knee6: real,       // collision: z_Ω⁶ of its frequency bound (§3.2.5); 0: none
}

// A unary leaf's own part (twin: UnaryEntry in src/batch/gpu/tables.rs): its robot, its
// parameters' index in the table of distinct ones, and its centre (target, circle or obstacle).
struct UnaryEntry {
    robot: u32,
    params: u32,
}

// The parameters unary leaves share, stored once per distinct set (twin: UnaryParams).
struct UnaryParams {
    kind: u32, // 0 goal RMPa, 1 goal RMPb, 2 damper, 3 obstacle
    goal: u32, // 0 fixed, 1 circle, 2 cycle
    cycle_start: u32,
    cycle_len: u32,
    group: u32, // goals of one group advance together; 0xffffffff: alone
    knots: u32,      // goal RMPa: first bump-integral knot (3 floats each) in `knots`
    knot_count: u32, // goal RMPa: number of knots
    pad: u32,
    w_u: real,
    w_l: real,
    sigma: real,
    beta: real,
    alpha: real,
    eta: real,
    c: real,
    epsilon: real,
    closing: real, // obstacle: the closing weight γ (§3.2.2)
    radius: real,
    omega: real,
    phase: real,
    tolerance: real,
    taper_end: real,   // obstacle: z at the cutoff (SPEC §3.2.1)
    taper_width: real, // obstacle: the taper's width in z; 0 without a cutoff
}

// A unary leaf whole: its entry and its parameters (unary.wgsl's `unary_leaf`).
struct UnaryLeaf {
    e: UnaryEntry,
    p: UnaryParams,
    center: vec3<real>, // target, circle centre or obstacle centre (z 0 in 2-D)
}

// m + μ n nᵀ + λ I, each block stored as xx, xy, xz, yy, yz, zz: a slot's metric pulled back
// into its robot (SPEC §3.1).
fn plus_pullback(m: array<real, 6>, mu: real, n: vec3<real>, lambda: real) -> array<real, 6> {
    return array<real, 6>(
        m[0] + mu * n.x * n.x + lambda,
        m[1] + mu * n.x * n.y,
        m[2] + mu * n.x * n.z,
        m[3] + mu * n.y * n.y + lambda,
        m[4] + mu * n.y * n.z,
        m[5] + mu * n.z * n.z + lambda,
    );
}

// Solves the d×d block m a = f (m as xx, xy, xz, yy, yz, zz) by Cholesky; w is 1 when m is
// positive definite and 0 (with a = 0) when it is not. A zero block (a robot on which no leaf
// acts) gives a = 0 with w = 1: the zero-metric rule of SPEC §3.2.1.
// CPU twin: `solve_block` in src/batch/cpu/resolve.rs.
fn solve_block(m: array<real, 6>, f_in: vec3<real>, dim: u32) -> vec4<real> {
    var zero = m[0] == 0.0 && m[1] == 0.0 && m[3] == 0.0;
    if dim == 3u {
        zero = zero && m[2] == 0.0 && m[4] == 0.0 && m[5] == 0.0;
    }
    if zero {
        return vec4<real>(0.0, 0.0, 0.0, 1.0);
    }
    var f = f_in;
    let a11 = m[0];
    let a21 = m[1];
    var a31 = m[2];
    let a22 = m[3];
    var a32 = m[4];
    var a33 = m[5];
    if dim == 2u {
        // The unused third axis: an identity row that leaves the 2×2 solve unchanged.
        a31 = 0.0;
        a32 = 0.0;
        a33 = 1.0;
        f.z = 0.0;
    }
    let floor: real = 1e-30;
    var ok = a11 > 0.0;
    let l11 = sqrt(max(a11, floor));
    let l21 = a21 / l11;
    let l31 = a31 / l11;
    let p22 = a22 - l21 * l21;
    ok = ok && p22 > PIVOT_MIN * a22;
    let l22 = sqrt(max(p22, floor));
    let l32 = (a32 - l31 * l21) / l22;
    let p33 = a33 - l31 * l31 - l32 * l32;
    ok = ok && p33 > PIVOT_MIN * a33;
    let l33 = sqrt(max(p33, floor));
    // L y = f, then Lᵀ a = y.
    let y1 = f.x / l11;
    let y2 = (f.y - l21 * y1) / l22;
    let y3 = (f.z - l31 * y1 - l32 * y2) / l33;
    let x3 = y3 / l33;
    let x2 = (y2 - l32 * x3) / l22;
    let x1 = (y1 - l21 * x2 - l31 * x3) / l11;
    if !ok {
        return vec4<real>(0.0);
    }
    return vec4<real>(x1, x2, x3, 1.0);
}
