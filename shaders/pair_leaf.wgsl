// Pair leaf p of copy b from `pairs` ([L][P + 1 with a neighbour collision], L = 1 where every
// copy shares the table, B where copies have leaves of their own), for the stages that bind it.

fn pair_leaf(b: u32, p: u32) -> PairLeaf {
    return pairs[leaf_copy(params, b) * (params.pairs + params.neighbours) + p];
}
