// Definitions shared by every stage; prepended to each shader when it is compiled.
// Twins: `Params`, `PairLeaf`, `UnaryLeaf` in src/batch/layout.rs; slot and RMP strides too.

struct Params {
    robots: u32,
    batch: u32,
    dim: u32,
    pairs: u32,
    unaries: u32,
    framework: u32, // 0 centralized, 1 decentralized
    pad0: u32,
    pad1: u32,
    time: f32,
    pad2: f32,
    pad3: f32,
    pad4: f32,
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
