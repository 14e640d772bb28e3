// Stage 3 (RMP-forest, SPEC §5): each robot solves its own d×d system M a = f by Cholesky.
// A metric that is not positive definite gives a = 0 and raises the robot's flag, which the
// host reports as a singular metric naming the robot (the CPU path's rule).
// CPU twin: src/batch/resolve.rs.

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> rmps: array<f32>;
@group(0) @binding(2) var<storage, read_write> accelerations: array<f32>;
@group(0) @binding(3) var<storage, read_write> singular: array<u32>;

// A pivot below this fraction of the largest diagonal entry counts as zero (f32 keeps about
// 7 digits; the f64 reference uses 1e-24 on the same ratio).
const PIVOT_MIN: f32 = 1e-10;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = flat_index(id, groups);
    if k >= params.batch * params.robots {
        return;
    }
    let b = k / params.robots;
    let i = k % params.robots;
    let o = k * ROBOT_RMP;
    var f = vec3<f32>(rmps[o], rmps[o + 1u], rmps[o + 2u]);
    var a11 = rmps[o + 3u];
    var a21 = rmps[o + 4u];
    var a31 = rmps[o + 5u];
    var a22 = rmps[o + 6u];
    var a32 = rmps[o + 7u];
    var a33 = rmps[o + 8u];
    if params.dim == 2u {
        // The unused third axis: an identity row that leaves the 2×2 solve unchanged.
        a31 = 0.0;
        a32 = 0.0;
        a33 = 1.0;
        f.z = 0.0;
    }
    let scale = max(max(abs(a11), abs(a22)), abs(a33));
    let tiny = PIVOT_MIN * scale;
    var ok = scale > 0.0 && a11 > tiny;
    let l11 = sqrt(max(a11, tiny));
    let l21 = a21 / l11;
    let l31 = a31 / l11;
    let p22 = a22 - l21 * l21;
    ok = ok && p22 > tiny;
    let l22 = sqrt(max(p22, tiny));
    let l32 = (a32 - l31 * l21) / l22;
    let p33 = a33 - l31 * l31 - l32 * l32;
    ok = ok && p33 > tiny;
    let l33 = sqrt(max(p33, tiny));
    // L y = f, then Lᵀ a = y.
    let y1 = f.x / l11;
    let y2 = (f.y - l21 * y1) / l22;
    let y3 = (f.z - l31 * y1 - l32 * y2) / l33;
    let x3 = y3 / l33;
    let x2 = (y2 - l32 * x3) / l22;
    let x1 = (y1 - l21 * x2 - l31 * x3) / l11;
    var a = vec3<f32>(x1, x2, x3);
    if !ok {
        a = vec3<f32>(0.0);
    }
    for (var c = 0u; c < params.dim; c++) {
        accelerations[soa(params, c, b, i)] = a[c];
    }
    if !ok {
        singular[k] = 1u; // sticky over a run: the host reports the robot afterwards
    }
}
