// Unary leaf u of copy b whole: its entry in `unaries` ([L][U], L as leaf_copy says) with its
// parameters from `unary_params` and its centre from `unary_centers` ([L][U][d]), for the
// stages that bind them.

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
