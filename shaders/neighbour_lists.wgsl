// Robot i's neighbour list, for the stages that bind the search's `lists` ([B][capacity])
// and `list_starts` ([B][N + 1]: robot i's list spans [list_starts[i], list_starts[i + 1]) of
// its copy's). A pipeline without a neighbour collision has no search and assembles its
// stages with no_neighbour_lists.wgsl in this file's place.

// Robot i's neighbours in copy b: its list's entries, none where its copy's lists ran out of
// room (the search's overflow, an error).
fn neighbour_count(b: u32, i: u32) -> u32 {
    let k = b * (params.robots + 1u) + i;
    return select(0u, list_starts[k + 1u] - list_starts[k], list_starts[k + 1u] <= params.capacity);
}

// Where robot i's list starts in copy b's lists (entry e is e after it).
fn neighbour_list(b: u32, i: u32) -> u32 {
    return b * params.capacity + list_starts[b * (params.robots + 1u) + i];
}

// Entry k of the lists.
fn neighbour_entry(k: u32) -> u32 {
    return lists[k];
}
