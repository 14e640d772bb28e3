// Unary leaf u of the layout whole: its entry in `unaries` with its parameters from
// `unary_params`, for the stages that bind both.

fn unary_leaf(u: u32) -> UnaryLeaf {
    let e = unaries[u];
    return UnaryLeaf(e, unary_params[e.params]);
}
