// Stage 2: each robot of each copy gathers its RMP in a fixed order, with no atomics
// (repeated runs are bit-identical): over its CSR range, the slots of its pair leaves and its
// own unary leaves, evaluated here (unary_term.wgsl); then, with a neighbour collision, its
// neighbour pairs in its list's order (neighbour_term.wgsl). At a monitored step's start it
// writes the energy of its unary leaves and its share of its neighbour pairs'. A ground robot
// then holds its height, and a look-ahead robot's own RMP joins.
// CPU twin: src/batch/cpu/reduce.rs.
#import unary_term
#import robot_state
#import sensed
#import neighbour_term
#import held
#import headed

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> offsets: array<u32>;
@group(0) @binding(2) var<storage, read> entries: array<u32>;
@group(0) @binding(3) var<storage, read> slots: array<real>;
@group(0) @binding(4) var<storage, read_write> rmps: array<real>;
@group(0) @binding(5) var<storage, read> clock: Clock;
@group(0) @binding(6) var<storage, read> pairs: array<PairLeaf>;
@group(0) @binding(7) var<storage, read> unaries: array<UnaryEntry>;
@group(0) @binding(8) var<storage, read> unary_params: array<UnaryParams>;
@group(0) @binding(9) var<storage, read> cycle_points: array<real>;
@group(0) @binding(10) var<storage, read> cycle_current: array<u32>;
@group(0) @binding(11) var<storage, read> knots: array<real>;              // goal RMPa: I, I', I''
@group(0) @binding(12) var<storage, read> positions: array<real>;
@group(0) @binding(13) var<storage, read> velocities: array<real>;
@group(0) @binding(14) var<storage, read> lists: array<u32>;  // [B][capacity]
@group(0) @binding(15) var<storage, read> list_starts: array<u32>;  // [B][N + 1]
@group(0) @binding(16) var<storage, read_write> energies: array<real>; // [B P], then [B][N]
@group(0) @binding(17) var<storage, read> unary_centers: array<real>; // [U][d]
@group(0) @binding(18) var<storage, read> held: array<u32>; // a held coordinate per robot, or NO_HELD
@group(0) @binding(19) var<storage, read> radii: array<real>; // neighbour_term.wgsl's
@group(0) @binding(20) var<storage, read> kinds: array<real>; // headed.wgsl's
@group(0) @binding(21) var<storage, read> headings: array<real>; // θ, v, ω per robot of each copy

// A robot's RMP resolved in its own coordinates (a ground robot's, docs/math.md §4.3): the
// held coordinate c's row and column cleared, its force zero and its diagonal the largest of
// the others (CPU twin: `hold` in src/team/kind.rs).
struct Held {
    f: vec3<real>,
    m: array<real, 6>,
}

fn hold(f: vec3<real>, m: array<real, 6>, c: u32) -> Held {
    var out = Held(f, m);
    var diagonal: real = 0.0;
    for (var u = 0u; u < params.dim; u++) {
        if u != c {
            diagonal = max(diagonal, abs(m[packed_index(u, u)]));
        }
        out.m[packed_index(u, c)] = 0.0;
    }
    out.m[packed_index(c, c)] = diagonal;
    out.f[c] = 0.0;
    return out;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = flat_index(id, groups);
    if k >= params.batch * params.robots {
        return;
    }
    let b = k / params.robots;
    let i = k % params.robots;
    let x = sensed_position(b, i);
    let v = robot_state(false, b, i);
    var f = vec3<real>(0.0);
    // M as xx, xy, xz, yy, yz, zz.
    var m = array<real, 6>(0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    var energy: real = 0.0;
    for (var e = offsets[i]; e < offsets[i + 1u]; e++) {
        let entry = entries[e];
        if (entry & ENTRY_UNARY) != 0u {
            let t = unary_term(b, entry & ~ENTRY_UNARY, x, v);
            f = f + t.f;
            m = plus_pullback(m, t.mu, t.n, t.lambda);
            energy = energy + t.energy;
            continue;
        }
        let end = entry % 2u;
        let o = (b * params.pairs + entry / 2u) * SLOT;
        f = f + vec3<real>(slots[o + 3u * end], slots[o + 3u * end + 1u], slots[o + 3u * end + 2u]);
        let n = vec3<real>(slots[o + 9u], slots[o + 10u], slots[o + 11u]);
        m = plus_pullback(m, slots[o + 6u + end], n, slots[o + 8u]);
    }
    if params.neighbours == 1u {
        let forest = params.framework == 1u;
        let near = neighbourhood(b, i, x, v);
        for (var e = 0u; e < near.count; e++) {
            let t = neighbour_term_at(near, b, i, e, forest);
            f = f + t.f;
            m = plus_pullback(m, t.mu, t.n, 0.0);
            energy = energy + t.energy;
        }
    }
    let c = held_coordinate(i);
    if c != NO_HELD {
        let h = hold(f, m, c);
        f = h.f;
        m = h.m;
    }
    if kind_of(i) == KIND_LOOK_AHEAD {
        // Its own RMP on its point (docs/math.md §4.5).
        let own = own_rmp(i, headings[3u * k], headings[3u * k + 2u], v.xy);
        f = vec3<real>(f.x + own.f.x, f.y + own.f.y, f.z);
        m[0] = m[0] + own.m.x;
        m[1] = m[1] + own.m.y;
        m[3] = m[3] + own.m.z;
        energy = energy + own.kinetic;
    }
    // Packed as `rmp_stride` says (common.wgsl).
    let o = k * rmp_stride(params);
    if params.dim == 2u {
        rmps[o] = f.x;
        rmps[o + 1u] = f.y;
        rmps[o + 2u] = m[0];
        rmps[o + 3u] = m[1];
        rmps[o + 4u] = m[3];
    } else {
        for (var c = 0u; c < 3u; c++) {
            rmps[o + c] = f[c];
        }
        for (var c = 0u; c < 6u; c++) {
            rmps[o + 3u + c] = m[c];
        }
    }
    if recording(params, clock) {
        energies[params.batch * params.pairs + k] = energy;
    }
}
