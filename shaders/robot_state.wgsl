// Robot r's position (buffer_is_position) or velocity in copy b, from the [d][B][N] `positions`
// and `velocities`, for the stages that bind both. Components are read without a loop
// (llvmpipe caps an invocation's loop trips, which a centralized solve spends on its rounds).

fn state_component(buffer_is_position: bool, b: u32, r: u32, c: u32) -> real {
    if buffer_is_position {
        return positions[soa(params, c, b, r)];
    }
    return velocities[soa(params, c, b, r)];
}

fn robot_state(buffer_is_position: bool, b: u32, r: u32) -> vec3<real> {
    var v = vec3<real>(state_component(buffer_is_position, b, r, 0u), state_component(buffer_is_position, b, r, 1u), 0.0);
    if params.dim == 3u {
        v.z = state_component(buffer_is_position, b, r, 2u);
    }
    return v;
}
