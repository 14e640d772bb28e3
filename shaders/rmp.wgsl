// Robot k's RMP after the reduction, read from `rmps` (packed as `rmp_stride` says in
// common.wgsl), for the stages that bind it: its force, and its metric as xx, xy, xz, yy, yz,
// zz (the third axis zero in 2-D).

fn robot_force(k: u32) -> vec3<real> {
    let o = k * rmp_stride(params);
    return vec3<real>(rmps[o], rmps[o + 1u], select(rmps[o + 2u], 0.0, params.dim == 2u));
}

fn robot_metric(k: u32) -> array<real, 6> {
    let o = k * rmp_stride(params);
    if params.dim == 2u {
        return array<real, 6>(rmps[o + 2u], rmps[o + 3u], 0.0, rmps[o + 4u], 0.0, 0.0);
    }
    return array<real, 6>(rmps[o + 3u], rmps[o + 4u], rmps[o + 5u], rmps[o + 6u], rmps[o + 7u], rmps[o + 8u]);
}
