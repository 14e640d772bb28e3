// Robots with a heading, for the stages that bind `kinds`: per robot KIND_ENTRY reals, a
// unicycle's (1, l, v_max, ω_max, …), a look-ahead robot's (2, l, c_a, η_a, c_h, η_h, …), zeros
// for another kind; a team without headings binds one entry of zeros. A look-ahead robot's own
// RMP on its point with θ̈ eliminated, and θ̈ from the point's acceleration (docs/math.md §4.5;
// CPU twin: src/team/look_ahead.rs).

const KIND_ENTRY: u32 = 8u;
const KIND_UNICYCLE: real = 1.0;
const KIND_LOOK_AHEAD: real = 2.0;

// Robot r's kind code (0: without a heading).
fn kind_of(r: u32) -> real {
    if KIND_ENTRY * r >= arrayLength(&kinds) {
        return 0.0;
    }
    return kinds[KIND_ENTRY * r];
}

// A look-ahead robot's own RMP on its point: force, metric (xx, xy, yy) and its own leaves'
// kinetic energy.
struct OwnRmp {
    f: vec2<real>,
    m: vec3<real>,
    kinetic: real,
}

// What both need of robot r at heading theta, turn rate omega and point velocity pd: the
// normal n = (−sin θ, cos θ), the axle's velocity ȧ = ṗ − l ω n, the heading's force
// f_θ = l η_a nᵀȧ − η_h ω and metric c_a l² + c_h.
struct LookAheadTerms {
    u: vec2<real>,
    n: vec2<real>,
    axle: vec2<real>,
    f_theta: real,
    m: real,
}

fn look_ahead_terms(r: u32, theta: real, omega: real, pd: vec2<real>) -> LookAheadTerms {
    let o = KIND_ENTRY * r;
    let l = kinds[o + 1u];
    let sc = real_sincos(theta);
    let n = vec2<real>(-sc.x, sc.y);
    let axle = vec2<real>(pd.x - l * omega * n.x, pd.y - l * omega * n.y);
    let f_theta = l * kinds[o + 3u] * (n.x * axle.x + n.y * axle.y) - kinds[o + 5u] * omega;
    return LookAheadTerms(vec2<real>(sc.y, sc.x), n, axle, f_theta, kinds[o + 2u] * l * l + kinds[o + 4u]);
}

fn own_rmp(r: u32, theta: real, omega: real, pd: vec2<real>) -> OwnRmp {
    let o = KIND_ENTRY * r;
    let l = kinds[o + 1u];
    let c_a = kinds[o + 2u];
    let eta_a = kinds[o + 3u];
    let t = look_ahead_terms(r, theta, omega, pd);
    let bend = c_a * l * omega * omega;
    let g = vec2<real>(-eta_a * t.axle.x - bend * t.u.x, -eta_a * t.axle.y - bend * t.u.y);
    let k = c_a * c_a * l * l / t.m;
    let w = c_a * l * t.f_theta / t.m;
    let metric = vec3<real>(c_a - k * t.n.x * t.n.x, -k * t.n.x * t.n.y, c_a - k * t.n.y * t.n.y);
    let kinetic = 0.5 * (c_a * (t.axle.x * t.axle.x + t.axle.y * t.axle.y) + kinds[o + 4u] * omega * omega);
    return OwnRmp(vec2<real>(g.x + w * t.n.x, g.y + w * t.n.y), metric, kinetic);
}

// θ̈ = (f_θ + c_a l nᵀ p̈) / m.
fn heading_acceleration(r: u32, theta: real, omega: real, pd: vec2<real>, pdd: vec2<real>) -> real {
    let o = KIND_ENTRY * r;
    let t = look_ahead_terms(r, theta, omega, pd);
    return (t.f_theta + kinds[o + 2u] * kinds[o + 1u] * (t.n.x * pdd.x + t.n.y * pdd.y)) / t.m;
}
