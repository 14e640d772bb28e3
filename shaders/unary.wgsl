// Unary leaf u of the layout whole: its entry in `unaries` with its parameters from
// `unary_params` and its centre from `unary_centers` ([U][d]), for the stages that bind them.

fn unary_leaf(u: u32) -> UnaryLeaf {
    let e = unaries[u];
    let o = u * params.dim;
    var center = vec3<real>(unary_centers[o], unary_centers[o + 1u], 0.0);
    if params.dim == 3u {
        center.z = unary_centers[o + 2u];
    }
    return UnaryLeaf(e, unary_params[e.params], center);
}
