// Unary leaf u of copy b whole: its entry in `unaries` ([L][U], L as leaf_copy says) with its
// parameters from `unary_params` and its centre from `unary_centers` ([L][U][d]), for the
// stages that bind them.

// Where a fixed or circling goal is at time t (a cycling goal's point is its cycle's).
fn goal_point(leaf: UnaryLeaf, t: real) -> vec3<real> {
    var g = leaf.center;
    if leaf.p.goal == 1u {
        let sc = real_sincos(leaf.p.omega * t + leaf.p.phase);
        g = g + vec3<real>(sc.y, sc.x, 0.0) * leaf.p.radius;
    }
    return g;
}

fn unary_leaf(b: u32, u: u32) -> UnaryLeaf {
    let k = leaf_copy(params, b) * params.unaries + u;
    let e = unaries[k];
    let o = k * params.dim;
    var center = vec3<real>(unary_centers[o], unary_centers[o + 1u], 0.0);
    if params.dim == 3u {
        center.z = unary_centers[o + 2u];
    }
    return UnaryLeaf(e, unary_params[e.params], center);
}
