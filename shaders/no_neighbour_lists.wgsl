// neighbour_lists.wgsl's stand-in for a pipeline without a neighbour collision (and so
// without a search): every robot's list is empty, and no stage reads `lists` or
// `list_starts`, which such a pipeline does not bind.

fn neighbour_count(b: u32, i: u32) -> u32 {
    return 0u;
}

fn neighbour_list(b: u32, i: u32) -> u32 {
    return 0u;
}

fn neighbour_entry(k: u32) -> u32 {
    return 0u;
}
