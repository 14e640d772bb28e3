// The integrator's part for robots with a heading, for the stages that bind `kinds`
// (headed.wgsl), `headings` (per robot of each copy: heading θ, v, ω) and `turns` (RK4 only:
// per robot of each copy a look-ahead robot's θ₀, ω₀, Σθ, Σω): a look-ahead robot's heading
// and turn rate step as its point does (docs/math.md §4.5), and a unicycle is driven over the
// step (§4.4). CPU twin: src/batch/cpu/headings.rs.
#import headed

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

// Robot k's (θ, ω) rates at its state, a look-ahead robot's: (ω, θ̈) from its point's velocity
// v and acceleration a.
fn turn_rates(k: u32, v: vec3<real>, a: vec3<real>) -> vec2<real> {
    let omega = headings[3u * k + 2u];
    return vec2<real>(omega, heading_acceleration(k % params.robots, headings[3u * k], omega, v.xy, a.xy));
}

// Semi-implicit Euler on a look-ahead robot's (θ, ω): ω += θ̈ dt, then θ += ω dt.
fn turn_euler(k: u32, v: vec3<real>, a: vec3<real>) {
    if kind_of(k % params.robots) != KIND_LOOK_AHEAD {
        return;
    }
    let rate = turn_rates(k, v, a);
    let omega = headings[3u * k + 2u] + rate.y * params.dt;
    headings[3u * k + 2u] = omega;
    headings[3u * k] = headings[3u * k] + omega * params.dt;
}

// At a step's end, from its start x0: a look-ahead robot's forward speed, a unicycle driven.
fn end_headings(k: u32, x0: vec3<real>) {
    let kind = kind_of(k % params.robots);
    if kind == KIND_LOOK_AHEAD {
        let sc = real_sincos(headings[3u * k]);
        let v = read_state(1u, k);
        headings[3u * k + 1u] = sc.y * v.x + sc.x * v.y;
    } else if kind == KIND_UNICYCLE {
        drive_unicycle(k, x0);
    }
}
