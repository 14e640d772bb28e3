// Stage 1: evaluate every pair leaf of every batch copy and pull it back into its robots
// (SPEC §3, §4, §5). One thread per (copy, pair); each writes one slot, and at a step's start
// with the monitor on, the leaf's energy (its share of the Lyapunov function, SPEC §6). Unary
// leaves have no slots: each robot evaluates its own in the reduction (reduce.wgsl).
// The pair mathematics is pair.wgsl's. CPU twin: src/batch/cpu/evaluate.rs.
#import pair
#import pair_leaf
#import robot_state
#import sensed

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> pairs: array<PairLeaf>;
@group(0) @binding(2) var<storage, read> positions: array<real>;
@group(0) @binding(3) var<storage, read> velocities: array<real>;
@group(0) @binding(4) var<storage, read_write> slots: array<real>;        // [B P][SLOT]
@group(0) @binding(5) var<storage, read> clock: Clock;
@group(0) @binding(6) var<storage, read_write> energies: array<real>;    // [B P], then [B][N]

fn put_energy(k: u32, e: real) {
    if recording(params, clock) {
        energies[k] = e;
    }
}

fn write_slot(k: u32, fa: vec3<real>, fb: vec3<real>, mu_a: real, mu_b: real, lambda: real, n: vec3<real>) {
    let o = k * SLOT;
    for (var c = 0u; c < 3u; c++) {
        slots[o + c] = fa[c];
        slots[o + 3u + c] = fb[c];
        slots[o + 9u + c] = n[c];
    }
    slots[o + 6u] = mu_a;
    slots[o + 7u] = mu_b;
    slots[o + 8u] = lambda;
}

fn evaluate_pair(b: u32, p: u32) {
    let leaf = pair_leaf(b, p);
    let xi = sensed_position(b, leaf.i);
    let xj = sensed_position(b, leaf.j);
    let vi = robot_state(false, b, leaf.i);
    let vj = robot_state(false, b, leaf.j);
    let k = b * params.pairs + p;
    if leaf.kind == 2u {
        // Distance RMPb on (x_i, x_j): M = c I on both robots, no coupling (SPEC §3.4); the
        // forest's copies see the same force, since ż^i = (v_i, 0) and J̇ = 0.
        let g = geometry(xi - xj, vec3<real>(0.0), 1.0, 0.0);
        var slope = 2.0 * (g.rho - leaf.length);
        var e = (g.rho - leaf.length) * (g.rho - leaf.length);
        if leaf.energy == 1u {
            let q = g.rho * g.rho - leaf.length * leaf.length;
            slope = 4.0 * g.rho * q;
            e = q * q;
        }
        let grad = g.n * (0.5 * leaf.alpha * slope);
        write_slot(k, -grad - vi * leaf.eta, grad - vj * leaf.eta, 0.0, 0.0, leaf.c, g.n);
        put_energy(k, 0.5 * leaf.c * (dot(vi, vi) + dot(vj, vj)) + 0.5 * leaf.alpha * e);
        return;
    }
    let s = leaf.scale;
    let g = geometry(xi - xj, vi - vj, s, leaf.offset);
    if params.framework == 0u {
        // Centralized: one RMP on the pair, pulled back into both robots (SPEC §3.1).
        let t = pair_terms(leaf, g.z, g.zd);
        let fm = force_and_metric(t, g.zd, g.zd);
        let a = (fm.x - fm.y * g.curvature) / s;
        let mu = fm.y / (s * s);
        let gyro = gyroscopic_force(leaf, g);
        write_slot(k, g.n * a + gyro, -g.n * a - gyro, mu, mu, 0.0, g.n);
        put_energy(k, 0.5 * t.g * g.zd * g.zd + t.phi);
        return;
    }
    // Decentralized: each robot's own copy (SPEC §5); robot j sees n → −n, ṙ → −ṙ.
    let zd_i = own_rate(g, g.n, vi, s);
    let t_i = pair_terms(leaf, g.z, zd_i);
    let fm_i = force_and_metric(t_i, zd_i, g.zd);
    let f_i = g.n * ((fm_i.x - fm_i.y * own_curvature(g, g.n, g.rd, vi, s)) / s);
    let zd_j = own_rate(g, -g.n, vj, s);
    let t_j = pair_terms(leaf, g.z, zd_j);
    let fm_j = force_and_metric(t_j, zd_j, g.zd);
    let f_j = -g.n * ((fm_j.x - fm_j.y * own_curvature(g, -g.n, -g.rd, vj, s)) / s);
    let gyro = gyroscopic_force(leaf, g);
    write_slot(k, f_i + gyro, f_j - gyro, fm_i.y / (s * s), fm_j.y / (s * s), 0.0, g.n);
    put_energy(k, 0.5 * (t_i.g * zd_i * zd_i + t_j.g * zd_j * zd_j) + t_i.phi);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = flat_index(id, groups);
    if k < params.batch * params.pairs {
        evaluate_pair(k / params.pairs, k % params.pairs);
    }
}
