// One unary leaf (SPEC §3.2, §3.5–§3.7) at its robot's state, as the reduction gathers it
// (reduce.wgsl): the force, the metric `μ n nᵀ + λ I`, and at a monitored step's start the
// leaf's energy, for the stages that bind `params`, `clock`, `unaries`, `unary_params`,
// `cycle_points`, `cycle_current` and `knots`. The same in both frameworks.
// CPU twin: src/batch/cpu/unary.rs.
#import pair
#import unary

struct UnaryTerm {
    f: vec3<real>,
    mu: real,
    lambda: real,
    n: vec3<real>,
    energy: real,
}

// g(t), ġ(t), g̈(t) of a goal (SPEC §3.5).
struct GoalMotion {
    g: vec3<real>,
    gd: vec3<real>,
    gdd: vec3<real>,
}

fn goal_motion(leaf: UnaryLeaf, b: u32, u: u32) -> GoalMotion {
    var m: GoalMotion;
    m.g = goal_point(leaf, clock_time(params, clock));
    m.gd = vec3<real>(0.0);
    m.gdd = vec3<real>(0.0);
    if leaf.p.goal == 1u {
        let angle = leaf.p.omega * clock_time(params, clock) + leaf.p.phase;
        let sc = real_sincos(angle);
        let dir = vec3<real>(sc.y, sc.x, 0.0);
        let side = vec3<real>(-sc.x, sc.y, 0.0);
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

// Unary leaf u of copy b at its robot's position x and velocity v.
fn unary_term(b: u32, u: u32, x: vec3<real>, v: vec3<real>) -> UnaryTerm {
    let leaf = unary_leaf(b, u);
    let energy = recording(params, clock);
    var out: UnaryTerm;
    out.n = vec3<real>(0.0);
    if leaf.p.kind == 2u {
        // Damper (SPEC §3.7).
        out.f = -v * leaf.p.eta;
        out.lambda = leaf.p.c;
        out.energy = 0.5 * leaf.p.c * dot(v, v);
        return out;
    }
    if leaf.p.kind == 3u {
        // Static obstacle: the collision GDS on |x − c|/R − 1 (SPEC §3.2).
        let g = geometry(x - leaf.center, v, leaf.p.radius, 1.0);
        let t = collision_terms(leaf.p.alpha, leaf.p.epsilon, leaf.p.eta, leaf.p.closing, leaf.p.taper_end, leaf.p.taper_width, 0.0, g.z, g.zd);
        let fm = force_and_metric(t, g.zd, g.zd);
        out.f = g.n * ((fm.x - fm.y * g.curvature) / leaf.p.radius);
        out.mu = fm.y / (leaf.p.radius * leaf.p.radius);
        out.n = g.n;
        out.energy = 0.5 * t.g * g.zd * g.zd + t.phi;
        return out;
    }
    let motion = goal_motion(leaf, b, u);
    let z = x - motion.g;
    let zd = v - motion.gd;
    if leaf.p.kind == 1u {
        // Goal RMPb (SPEC §3.6); the curvature term of z = x − g(t) is −g̈.
        out.f = -z * leaf.p.alpha - zd * leaf.p.eta + motion.gdd * leaf.p.c;
        out.lambda = leaf.p.c;
        out.energy = 0.5 * leaf.p.c * dot(zd, zd) + 0.5 * leaf.p.alpha * dot(z, z);
        return out;
    }
    // Goal RMPa (SPEC §3.5).
    let s2 = leaf.p.sigma * leaf.p.sigma;
    let r = length(z);
    let gamma = real_exp(-r * r / (2.0 * s2));
    let w = gamma * leaf.p.w_u + (1.0 - gamma) * leaf.p.w_l;
    let grad_w = z * (-(leaf.p.w_u - leaf.p.w_l) * gamma / s2);
    let xi = zd * dot(grad_w, zd) - grad_w * (0.5 * dot(zd, zd));
    let grad_phi = z * (leaf.p.beta * w * soft_normalizer(leaf.p.alpha, r));
    out.f = -grad_phi - zd * (leaf.p.eta * w) - xi + motion.gdd * w;
    out.lambda = w;
    if energy {
        out.energy = 0.5 * w * dot(zd, zd) + goal_potential(leaf, r);
    }
    return out;
}
