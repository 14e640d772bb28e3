// Unary leaf u of the layout whole: its entry in `unaries` with its parameters from
// `unary_params`, for the stages that bind both.

fn unary_leaf(u: u32) -> UnaryLeaf {
    let e = unaries[u];
    let p = unary_params[e.params];
    return UnaryLeaf(
        e.robot, e.cx, e.cy, e.cz, p.kind, p.goal, p.cycle_start, p.cycle_len, p.group, p.knots, p.knot_count,
        p.w_u, p.w_l, p.sigma, p.beta, p.alpha, p.eta, p.c, p.epsilon, p.radius, p.omega, p.phase, p.tolerance,
        p.taper_end, p.taper_width,
    );
}
