// A unicycle driven over the step (docs/math.md §4.4; CPU twin: Unicycle::drive in
// src/team/unicycle.rs), for the stages that bind `unicycles` (per robot: look-ahead l, largest
// |v|, largest |ω|, then a zero; a team without unicycles binds one entry of zeros, and l = 0
// marks a robot of another kind) and `drive` (per robot of each copy: heading θ, v, ω).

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
    if 4u * r >= arrayLength(&unicycles) {
        return;
    }
    let l = unicycles[4u * r];
    if l == 0.0 {
        return;
    }
    let u = read_state(1u, k);
    let theta = drive[3u * k];
    let sc = real_sincos(theta);
    let v = clip_command(sc.y * u.x + sc.x * u.y, unicycles[4u * r + 1u], k);
    let w = clip_command((-sc.x * u.x + sc.y * u.y) / l, unicycles[4u * r + 2u], k);
    write_state(1u, k, vec3<real>(v * sc.y - l * w * sc.x, v * sc.x + l * w * sc.y, 0.0));
    let heading = theta + params.dt * w;
    let turned = real_sincos(heading);
    let axle = vec2<real>(x0.x - l * sc.y, x0.y - l * sc.x);
    let point = vec2<real>(axle.x + params.dt * v * sc.y + l * turned.y, axle.y + params.dt * v * sc.x + l * turned.x);
    write_state(0u, k, vec3<real>(point, 0.0));
    drive[3u * k] = heading;
    drive[3u * k + 1u] = v;
    drive[3u * k + 2u] = w;
}
