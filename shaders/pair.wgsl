// The pair leaves' mathematics, shared by the stages that evaluate pairs (evaluate.wgsl, the
// neighbour collision's stage and the centralized solve's couplings): the pair geometry of
// SPEC §3.1, the 1-D GDS terms of the collision (with its cutoff, §3.2.1) and distance leaves,
// and the force and metric they pull back (§2, §5). Pure functions of their arguments.

// The pair geometry of SPEC §3.1 (n is the first axis for coincident points).
struct Geometry {
    rho: real,
    n: vec3<real>,
    rd: vec3<real>,
    z: real,
    zd: real,
    curvature: real,
}

fn geometry(r: vec3<real>, rd: vec3<real>, s: real, o: real) -> Geometry {
    var g: Geometry;
    g.rho = length(r);
    if g.rho < RHO_MIN {
        g.n = vec3<real>(1.0, 0.0, 0.0);
    } else {
        g.n = r / g.rho;
    }
    g.rd = rd;
    let nrd = dot(g.n, rd);
    g.curvature = max(dot(rd, rd) - nrd * nrd, 0.0) / (max(g.rho, RHO_MIN) * s);
    g.z = g.rho / s - o;
    g.zd = nrd / s;
    return g;
}

// Robot-side rates of the forest (SPEC §5), for the end whose direction is n.
fn own_rate(g: Geometry, n: vec3<real>, v: vec3<real>, s: real) -> real {
    return dot(n, v) / s;
}

fn own_curvature(g: Geometry, n: vec3<real>, rd: vec3<real>, v: vec3<real>, s: real) -> real {
    return (dot(rd, v) - dot(n, rd) * dot(n, v)) / (max(g.rho, RHO_MIN) * s);
}

// ScalarTerms of a 1-D GDS: g, dg_dz, dg_dzd, dphi, b, phi.
struct Terms {
    g: real,
    dg_dz: real,
    dg_dzd: real,
    dphi: real,
    b: real,
    phi: real,
}

// The collision GDS (SPEC §3.2) with its optional C² taper to zero at the cutoff (§3.2.1).
// CPU twin: `Collision::terms_in` in src/leaves/collision.rs.
// The taper of SPEC §3.2.1 at z: (τ, dτ/dz). CPU twin: `Taper::factor`.
fn taper_factor(taper_end: real, taper_width: real, z: real) -> vec2<real> {
    let t = clamp((z - (taper_end - taper_width)) / taper_width, 0.0, 1.0);
    let tau = 1.0 - t * t * t * (t * (6.0 * t - 15.0) + 10.0);
    return vec2<real>(tau, -30.0 * t * t * (1.0 - t) * (1.0 - t) / taper_width);
}

// Under a frequency bound (knee6 = z_Ω⁶ > 0) the metric floor is ε (1 + z_Ω⁶ z⁻⁶) (§3.2.5).
fn collision_terms(alpha: real, epsilon: real, eta: real, closing_weight: real, taper_end: real, taper_width: real, knee6: real, z_in: real, zd: real) -> Terms {
    let z = max(z_in, COLLISION_Z_MIN);
    var w = 1.0 / (z * z * z * z);
    var dw = -4.0 * w / z;
    if taper_width > 0.0 {
        let tau = taper_factor(taper_end, taper_width, z_in);
        dw = dw * tau.x + w * tau.y;
        w = w * tau.x;
    }
    var floor = epsilon;
    var dfloor = real(0.0);
    if knee6 > 0.0 {
        let inverse = 1.0 / z;
        let cube = inverse * inverse * inverse;
        let rise = (epsilon * knee6) * cube * cube;
        floor = epsilon + rise;
        dfloor = -6.0 * rise * inverse;
    }
    let closing = closing_weight * min(zd, 0.0);
    let u = floor + closing * zd;
    let g = w * u;
    var dg_dz = dw * u;
    if knee6 > 0.0 {
        dg_dz = dw * u + w * dfloor;
    }
    return Terms(g, dg_dz, w * 2.0 * closing, alpha * w * dw, eta * g, 0.5 * alpha * w * w);
}

// 6t⁵ − 15t⁴ + 10t³ on t clamped to [0, 1] (WGSL's own smoothstep is the cubic).
fn quintic_step(t_in: real) -> real {
    let t = clamp(t_in, 0.0, 1.0);
    return t * t * t * (t * (6.0 * t - 15.0) + 10.0);
}

// The anticipatory weight ψ σ of a pair on a collision course (§3.2.4): the closest
// approach's time t* within the horizon, its miss |p| under 2 s, ρ within the reach, and the
// side that widens the miss. CPU twin: `Anticipation::weight`.
fn anticipation_weight(leaf: PairLeaf, g: Geometry) -> real {
    let nrd = dot(g.n, g.rd);
    let speed2 = dot(g.rd, g.rd);
    let closing = -(g.rho * nrd);
    if closing <= 0.0 || speed2 <= 0.0 || g.rho >= leaf.reach {
        return 0.0;
    }
    let inv_scale = 1.0 / leaf.scale;
    let inv_speed = 1.0 / sqrt(max(speed2, real(1e-30)));
    let time = closing * inv_speed * inv_speed;
    let half = 0.5 * leaf.horizon;
    let soon = quintic_step(time * (1.0 / (ANTICIPATION_LEAD_IN * leaf.horizon))) * (1.0 - quintic_step((time - half) * (2.0 / leaf.horizon)));
    let perpendicular = max(speed2 - nrd * nrd, 0.0);
    let miss = g.rho * sqrt(perpendicular) * inv_speed;
    let course = 1.0 - quintic_step((miss * inv_scale - 1.0) * (1.0 / (ANTICIPATION_MISS - 1.0)));
    let reach = 0.5 * leaf.reach;
    let near = 1.0 - quintic_step((g.rho - reach) * (2.0 / leaf.reach));
    let offset = g.rho * (g.rd.y * g.n.x - g.rd.x * g.n.y) * inv_speed;
    let side = clamp(offset * inv_scale * (1.0 / ANTICIPATION_SIDE) + 1.0, -1.0, 1.0);
    return soon * course * near * side;
}

// Whether the anticipatory weight can be non-zero for a pair at ρ² = rho2 closing at
// closing = −rᵀṙ with |ṙ|² = speed2, its scale at most leaf.scale: closing, t* < T and
// |p| < m s, tested across with margins of 256 ε (docs/math.md §3.2.4, "Where the weight is
// exactly zero"). CPU twin: `Anticipation::may_act`.
fn anticipation_may_act(leaf: PairLeaf, rho2: real, closing: real, speed2: real) -> bool {
    let wide = 256.0 * REAL_EPSILON;
    let head_on = 4.0 * closing * closing >= rho2 * speed2;
    let later = head_on && closing >= leaf.horizon * speed2 * (1.0 + wide);
    let miss = ANTICIPATION_MISS * leaf.scale;
    let near = rho2 * speed2 - closing * closing < speed2 * (miss * miss * (1.0 + wide) + wide * rho2);
    return closing > 0.0 && !later && near;
}

// Whether the leaf has a gyroscopic pair force: a collision leaf with κ ≠ 0 and a cutoff
// (§3.2.3). CPU twin: `Collision::has_gyroscopic`.
fn has_gyroscopic(leaf: PairLeaf) -> bool {
    return leaf.kind == 0u && leaf.gyroscopic != 0.0 && leaf.taper_width != 0.0;
}

// Whether an anticipation weights its gyroscopic force (§3.2.4): then, and only then, the leaf
// acts beyond its cutoff. CPU twin: `Collision::anticipating`.
fn anticipating(leaf: PairLeaf) -> bool {
    return has_gyroscopic(leaf) && leaf.horizon > 0.0;
}

// The workless gyroscopic pair force on the pair's first robot, κ τ(z) A ṙ with A ṙ =
// (ṙ_y, −ṙ_x, 0) (§3.2.3), or κ ψ σ A ṙ with an anticipation (§3.2.4); the second takes its
// negative. Zero without a cutoff. CPU twin: `Collision::gyroscopic_force`.
fn gyroscopic_force(leaf: PairLeaf, g: Geometry) -> vec3<real> {
    if !has_gyroscopic(leaf) {
        return vec3<real>(0.0);
    }
    var k: real;
    if anticipating(leaf) {
        k = leaf.gyroscopic * anticipation_weight(leaf, g);
    } else {
        k = leaf.gyroscopic * taper_factor(leaf.taper_end, leaf.taper_width, g.z).x;
    }
    if k == 0.0 {
        return vec3<real>(0.0);
    }
    return vec3<real>(k * g.rd.y, -(k * g.rd.x), 0.0);
}

fn distance_terms(c: real, alpha: real, eta: real, z: real) -> Terms {
    return Terms(c, 0.0, 0.0, alpha * z, eta, 0.5 * alpha * z * z);
}

fn pair_terms(leaf: PairLeaf, z: real, zd: real) -> Terms {
    if leaf.kind == 0u {
        return collision_terms(leaf.alpha, leaf.epsilon, leaf.eta, leaf.closing, leaf.taper_end, leaf.taper_width, leaf.knee6, z, zd);
    }
    return distance_terms(leaf.c, leaf.alpha, leaf.eta, z);
}

// (f, M) of SPEC §2 (1-D) and §5.
fn force_and_metric(t: Terms, zd_own: real, zd_true: real) -> vec2<real> {
    let m = t.g + 0.5 * zd_own * t.dg_dzd;
    let f = -t.dphi - t.b * zd_own - 0.5 * t.dg_dz * zd_true * zd_own;
    return vec2<real>(f, m);
}
