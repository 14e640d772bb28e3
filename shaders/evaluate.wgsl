// Stage 1: evaluate every pair and unary leaf of every batch copy and pull it back into its
// robots (SPEC §3, §4, §5). One thread per (copy, leaf); each writes one slot, and at a step's
// start with the monitor on, the leaf's energy (its share of the Lyapunov function, SPEC §6).
// The pair mathematics is pair.wgsl's. CPU twin: src/batch/cpu/evaluate.rs.

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> pairs: array<PairLeaf>;
@group(0) @binding(2) var<storage, read> unaries: array<UnaryEntry>;
@group(0) @binding(3) var<storage, read> cycle_points: array<real>;
@group(0) @binding(4) var<storage, read> cycle_current: array<u32>;
@group(0) @binding(5) var<storage, read> positions: array<real>;
@group(0) @binding(6) var<storage, read> velocities: array<real>;
@group(0) @binding(7) var<storage, read_write> slots: array<real>;
@group(0) @binding(8) var<storage, read> clock: Clock;
@group(0) @binding(9) var<storage, read> knots: array<real>;              // goal RMPa: I, I', I''
@group(0) @binding(10) var<storage, read_write> energies: array<real>;    // [B (P + U)]
@group(0) @binding(11) var<storage, read> unary_params: array<UnaryParams>;

// Whether this evaluation records the leaves' energies: the monitor on, at a step's start.
fn recording() -> bool {
    return params.monitor == 1u && clock.fraction == 0.0;
}

fn put_energy(k: u32, e: real) {
    if recording() {
        energies[k] = e;
    }
}

fn load(buffer_is_position: bool, b: u32, r: u32) -> vec3<real> {
    var v = vec3<real>(0.0);
    for (var k = 0u; k < params.dim; k++) {
        if buffer_is_position {
            v[k] = positions[soa(params, k, b, r)];
        } else {
            v[k] = velocities[soa(params, k, b, r)];
        }
    }
    return v;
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
    let leaf = pairs[p];
    let xi = load(true, b, leaf.i);
    let xj = load(true, b, leaf.j);
    let vi = load(false, b, leaf.i);
    let vj = load(false, b, leaf.j);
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
        write_slot(k, g.n * a, -g.n * a, mu, mu, 0.0, g.n);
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
    write_slot(k, f_i, f_j, fm_i.y / (s * s), fm_j.y / (s * s), 0.0, g.n);
    put_energy(k, 0.5 * (t_i.g * zd_i * zd_i + t_j.g * zd_j * zd_j) + t_i.phi);
}

// g(t), ġ(t), g̈(t) of a goal (SPEC §3.5).
struct GoalMotion {
    g: vec3<real>,
    gd: vec3<real>,
    gdd: vec3<real>,
}

fn goal_motion(leaf: UnaryLeaf, b: u32, u: u32) -> GoalMotion {
    var m: GoalMotion;
    m.g = vec3<real>(leaf.e.cx, leaf.e.cy, leaf.e.cz);
    m.gd = vec3<real>(0.0);
    m.gdd = vec3<real>(0.0);
    if leaf.p.goal == 1u {
        let angle = leaf.p.omega * clock_time(params, clock) + leaf.p.phase;
        let sc = real_sincos(angle);
        let dir = vec3<real>(sc.y, sc.x, 0.0);
        let side = vec3<real>(-sc.x, sc.y, 0.0);
        m.g = m.g + dir * leaf.p.radius;
        m.gd = side * (leaf.p.radius * leaf.p.omega);
        m.gdd = -dir * (leaf.p.radius * leaf.p.omega * leaf.p.omega);
    } else if leaf.p.goal == 2u {
        let point = leaf.p.cycle_start + cycle_current[b * params.unaries + u];
        m.g = vec3<real>(cycle_points[3u * point], cycle_points[3u * point + 1u], cycle_points[3u * point + 2u]);
    }
    if params.dim == 2u {
        m.g.z = 0.0;
    }
    return m;
}

fn soft_normalizer(alpha: real, r: real) -> real {
    let ar = alpha * r;
    if ar < 1e-6 {
        return alpha * (1.0 - ar * ar / 3.0);
    }
    return real_tanh(ar) / r;
}

// Goal RMPa's potential by the split of SPEC §6: (β w_l/α) ln cosh(α r) plus β (w_u − w_l)
// times the bump integral, interpolated between its knots (twin: GoalA::potential_in).
fn goal_potential(leaf: UnaryLeaf, r: real) -> real {
    let ar = abs(leaf.p.alpha * r);
    var ln_cosh = 0.5 * ar * ar;
    if ar >= 1e-4 {
        ln_cosh = ar + real_log1p(real_exp(-2.0 * ar)) - 0.6931471805599453;
    }
    var outer: real = 0.0;
    if leaf.p.alpha > 0.0 {
        outer = leaf.p.beta * leaf.p.w_l / leaf.p.alpha * ln_cosh;
    }
    let h = min(leaf.p.sigma, 1.0 / max(leaf.p.alpha, 1e-30)) / 8.0;
    let last = leaf.p.knot_count - 1u;
    let o = leaf.p.knots;
    var bump = knots[3u * (o + last)];
    if r < h * real(last) {
        let k = min(u32(floor(r / h)), last - 1u);
        let t = r / h - real(k);
        let p = 3u * (o + k);
        let t2 = t * t;
        let t3 = t2 * t;
        let t4 = t3 * t;
        let t5 = t4 * t;
        let h00 = 1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5;
        let h10 = t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5;
        let h20 = 0.5 * t2 - 1.5 * t3 + 1.5 * t4 - 0.5 * t5;
        let h01 = 10.0 * t3 - 15.0 * t4 + 6.0 * t5;
        let h11 = -4.0 * t3 + 7.0 * t4 - 3.0 * t5;
        let h21 = 0.5 * t3 - t4 + 0.5 * t5;
        bump = h00 * knots[p] + h10 * h * knots[p + 1u] + h20 * h * h * knots[p + 2u] + h01 * knots[p + 3u]
            + h11 * h * knots[p + 4u] + h21 * h * h * knots[p + 5u];
    }
    return outer + leaf.p.beta * (leaf.p.w_u - leaf.p.w_l) * bump;
}

fn evaluate_unary(b: u32, u: u32) {
    let leaf = unary_leaf(u);
    let x = load(true, b, leaf.e.robot);
    let v = load(false, b, leaf.e.robot);
    let k = params.batch * params.pairs + b * params.unaries + u;
    let none = vec3<real>(0.0);
    if leaf.p.kind == 2u {
        write_slot(k, -v * leaf.p.eta, none, 0.0, 0.0, leaf.p.c, none); // damper (SPEC §3.7)
        put_energy(k, 0.5 * leaf.p.c * dot(v, v));
        return;
    }
    if leaf.p.kind == 3u {
        // Static obstacle: the collision GDS on |x − c|/R − 1 (SPEC §3.2).
        let g = geometry(x - vec3<real>(leaf.e.cx, leaf.e.cy, leaf.e.cz), v, leaf.p.radius, 1.0);
        let t = collision_terms(leaf.p.alpha, leaf.p.epsilon, leaf.p.eta, leaf.p.taper_end, leaf.p.taper_width, g.z, g.zd);
        let fm = force_and_metric(t, g.zd, g.zd);
        let a = (fm.x - fm.y * g.curvature) / leaf.p.radius;
        write_slot(k, g.n * a, none, fm.y / (leaf.p.radius * leaf.p.radius), 0.0, 0.0, g.n);
        put_energy(k, 0.5 * t.g * g.zd * g.zd + t.phi);
        return;
    }
    let motion = goal_motion(leaf, b, u);
    let z = x - motion.g;
    let zd = v - motion.gd;
    if leaf.p.kind == 1u {
        // Goal RMPb (SPEC §3.6); the curvature term of z = x − g(t) is −g̈.
        let f = -z * leaf.p.alpha - zd * leaf.p.eta + motion.gdd * leaf.p.c;
        write_slot(k, f, none, 0.0, 0.0, leaf.p.c, none);
        put_energy(k, 0.5 * leaf.p.c * dot(zd, zd) + 0.5 * leaf.p.alpha * dot(z, z));
        return;
    }
    // Goal RMPa (SPEC §3.5).
    let s2 = leaf.p.sigma * leaf.p.sigma;
    let r = length(z);
    let gamma = real_exp(-r * r / (2.0 * s2));
    let w = gamma * leaf.p.w_u + (1.0 - gamma) * leaf.p.w_l;
    let grad_w = z * (-(leaf.p.w_u - leaf.p.w_l) * gamma / s2);
    let xi = zd * dot(grad_w, zd) - grad_w * (0.5 * dot(zd, zd));
    let grad_phi = z * (leaf.p.beta * w * soft_normalizer(leaf.p.alpha, r));
    let f = -grad_phi - zd * (leaf.p.eta * w) - xi + motion.gdd * w;
    write_slot(k, f, none, 0.0, 0.0, w, none);
    if recording() {
        energies[k] = 0.5 * w * dot(zd, zd) + goal_potential(leaf, r);
    }
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = flat_index(id, groups);
    let pair_slots = params.batch * params.pairs;
    if k < pair_slots {
        evaluate_pair(k / params.pairs, k % params.pairs);
    } else if k < pair_slots + params.batch * params.unaries {
        let u = k - pair_slots;
        evaluate_unary(u / params.unaries, u % params.unaries);
    }
}
