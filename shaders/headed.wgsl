// Robots with a heading, for the stages that bind `kinds` (per robot KIND_ENTRY reals: a
// unicycle's (1, l, v_max, ω_max, …), a look-ahead robot's (2, l, c_a, η_a, c_h, η_h, …), zeros
// for another kind; a team without headings binds one entry of zeros) and `headings` (per robot
// of each copy: heading θ, v, ω). A unicycle is driven over the step (docs/math.md §4.4; CPU
// twin: Unicycle::drive in src/team/unicycle.rs).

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

// x clipped to [−limit, limit], raising robot k's limit flag where it clips.
fn clip_command(x: real, limit: real, k: u32) -> real {
    if abs(x) > limit {
        atomicOr(&limited[k / 32u], 1u << (k % 32u));
        return sign(x) * limit;
    }
    return x;
}

// Robot k (of copy k / N), if it is a unicycle, from its step's start x0 toward the velocity
// the integrator gave its look-ahead point: the commands that give it, clipped, held over the
// step while the pose takes an Euler step; its point's position and velocity are replaced.
fn drive_unicycle(k: u32, x0: vec3<real>) {
    let r = k % params.robots;
    if kind_of(r) != KIND_UNICYCLE {
        return;
    }
    let o = KIND_ENTRY * r;
    let l = kinds[o + 1u];
    let u = read_state(1u, k);
    let theta = headings[3u * k];
    let sc = real_sincos(theta);
    let v = clip_command(sc.y * u.x + sc.x * u.y, kinds[o + 2u], k);
    let w = clip_command((-sc.x * u.x + sc.y * u.y) / l, kinds[o + 3u], k);
    write_state(1u, k, vec3<real>(v * sc.y - l * w * sc.x, v * sc.x + l * w * sc.y, 0.0));
    let heading = theta + params.dt * w;
    let turned = real_sincos(heading);
    let axle = vec2<real>(x0.x - l * sc.y, x0.y - l * sc.x);
    let point = vec2<real>(axle.x + params.dt * v * sc.y + l * turned.y, axle.y + params.dt * v * sc.x + l * turned.x);
    write_state(0u, k, vec3<real>(point, 0.0));
    headings[3u * k] = heading;
    headings[3u * k + 1u] = v;
    headings[3u * k + 2u] = w;
}
