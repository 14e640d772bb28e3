// A robot's held coordinate (a ground robot's z, docs/math.md §4.3), or NO_HELD, for the
// stages that bind `held`: a team without one binds a single NO_HELD, so that the table costs
// nothing where no robot holds a coordinate (CPU: `BatchLayout::held`).
fn held_coordinate(i: u32) -> u32 {
    if i < arrayLength(&held) {
        return held[i];
    }
    return NO_HELD;
}
