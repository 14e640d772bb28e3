// Robot r's position as copy b's leaves see it (BatchLayout::sensing): its true position plus
// σ times the first d of four standard normal draws keyed by (robot, step, rollout, stream 4)
// under the seed (philox.wgsl), the same in every evaluation of a step; the true position
// without sensing noise. For the stages that bind `params`, `clock`, `positions` and
// `velocities`. CPU twin: `Sensing::noise` in src/batch/layout.rs.
#import philox
#import robot_state

const STREAM_SENSING: u32 = 4u;

fn sensed_position(b: u32, r: u32) -> vec3<real> {
    let x = robot_state(true, b, r);
    if params.sensing == 0.0 {
        return x;
    }
    let w = philox4x32_10(vec4<u32>(r, clock.step, params.first_rollout + b, STREAM_SENSING), vec2<u32>(params.seed_lo, params.seed_hi));
    let z = vec4<f32>(normal_pair(w.x, w.y), normal_pair(w.z, w.w));
    var noise = vec3<real>(real(z.x), real(z.y), 0.0);
    if params.dim == 3u {
        noise.z = real(z.z);
    }
    return x + params.sensing * noise;
}
