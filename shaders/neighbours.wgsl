// The neighbour search on the GPU (SPEC §3.2.1; CPU twin: src/neighbours.rs): each copy's
// robots hashed by cell into a table of `table` buckets (a power of two, about 2N), counted with
// integer atomics, the counts scanned into bucket starts, the robots scattered into their
// buckets, and each robot's neighbours gathered from the 3^d buckets around its cell into a list
// of at most `capacity`, sorted by index; a robot with more keeps its largest count in
// `overflow`, which the host turns into an error naming it. The scatter's order within a bucket
// depends on the scheduler; the sorted lists do not. After the scalar's prelude and common.wgsl.

struct SearchParams {
    robots: u32,
    batch: u32,
    dim: u32,
    table: u32,
    capacity: u32,
    blocks: u32, // scan blocks per copy, SCAN_BLOCK buckets each
    pad0: u32,
    pad1: u32,
    cell: real,
    radius2: real,
}

@group(0) @binding(0) var<uniform> params: SearchParams;
@group(0) @binding(1) var<storage, read> positions: array<real>; // [d][B][N]
@group(0) @binding(2) var<storage, read_write> bucket: array<u32>; // [B][N]
@group(0) @binding(3) var<storage, read_write> counts: array<atomic<u32>>; // [B][table]
@group(0) @binding(4) var<storage, read_write> starts: array<u32>; // [B][table]
@group(0) @binding(5) var<storage, read_write> block_sums: array<u32>; // [B][blocks]
@group(0) @binding(6) var<storage, read_write> sorted: array<u32>; // [B][N]
@group(0) @binding(7) var<storage, read_write> lists: array<u32>; // [B][N][capacity]
@group(0) @binding(8) var<storage, read_write> found: array<u32>; // [B][N] neighbours found
@group(0) @binding(9) var<storage, read_write> overflow: array<u32>; // [B][N] the most found beyond capacity, sticky

const SCAN_THREADS: u32 = 256u;
const SCAN_BLOCK: u32 = 1024u; // four buckets per thread

fn position(b: u32, i: u32) -> vec3<real> {
    var p = vec3<real>(0.0);
    for (var c = 0u; c < params.dim; c++) {
        p[c] = positions[(c * params.batch + b) * params.robots + i];
    }
    return p;
}

// The cell of a point, clamped so that far robots still have one (their pairs are decided by
// distance like any other).
fn cell_of(p: vec3<real>) -> vec3<i32> {
    let limit = real(1073741824.0);
    let c = clamp(floor(p / params.cell), vec3<real>(-limit), vec3<real>(limit));
    return vec3<i32>(c);
}

fn hash(c: vec3<i32>) -> u32 {
    var h = (bitcast<u32>(c.x) * 0x9E3779B1u) ^ (bitcast<u32>(c.y) * 0x85EBCA77u) ^ (bitcast<u32>(c.z) * 0xC2B2AE3Du);
    h = h ^ (h >> 15u);
    return h & (params.table - 1u);
}

// Empties the buckets' counts before a search.
@compute @workgroup_size(64)
fn clear(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = flat_index(id, groups);
    if k < params.batch * params.table {
        atomicStore(&counts[k], 0u);
    }
}

// Each robot's bucket, and the buckets' counts.
@compute @workgroup_size(64)
fn keys(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = flat_index(id, groups);
    if k >= params.batch * params.robots {
        return;
    }
    let b = k / params.robots;
    let key = hash(cell_of(position(b, k % params.robots)));
    bucket[k] = key;
    atomicAdd(&counts[b * params.table + key], 1u);
}

var<workgroup> scan: array<u32, 256>;

// Exclusive scan of one block of SCAN_BLOCK counts of copy id.y into `starts`, its total into
// `block_sums`.
@compute @workgroup_size(256)
fn scan_blocks(@builtin(local_invocation_id) local: vec3<u32>, @builtin(workgroup_id) group: vec3<u32>) {
    let t = local.x;
    let g = group.x;
    let b = group.y;
    let base = b * params.table + g * SCAN_BLOCK + t * 4u;
    var values = array<u32, 4>(0u, 0u, 0u, 0u);
    var sum = 0u;
    for (var e = 0u; e < 4u; e++) {
        if g * SCAN_BLOCK + t * 4u + e < params.table {
            values[e] = atomicLoad(&counts[base + e]);
        }
        sum += values[e];
    }
    scan[t] = sum;
    workgroupBarrier();
    // Hillis–Steele inclusive scan of the threads' sums.
    for (var step = 1u; step < SCAN_THREADS; step *= 2u) {
        let add = select(0u, scan[t - step], t >= step);
        workgroupBarrier();
        scan[t] += add;
        workgroupBarrier();
    }
    var running = scan[t] - sum;
    for (var e = 0u; e < 4u; e++) {
        if g * SCAN_BLOCK + t * 4u + e < params.table {
            starts[base + e] = running;
        }
        running += values[e];
    }
    if t == SCAN_THREADS - 1u {
        block_sums[b * params.blocks + g] = scan[t];
    }
}

// Exclusive scan of copy id.x's block totals, in order, by one thread.
@compute @workgroup_size(1)
fn scan_totals(@builtin(workgroup_id) group: vec3<u32>) {
    let b = group.x;
    var running = 0u;
    for (var g = 0u; g < params.blocks; g++) {
        let total = block_sums[b * params.blocks + g];
        block_sums[b * params.blocks + g] = running;
        running += total;
    }
}

// Adds each block's offset to its starts, and sets the buckets' scatter cursors to them.
@compute @workgroup_size(64)
fn scan_apply(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = flat_index(id, groups);
    if k >= params.batch * params.table {
        return;
    }
    let b = k / params.table;
    let j = k % params.table;
    let start = starts[k] + block_sums[b * params.blocks + j / SCAN_BLOCK];
    starts[k] = start;
    atomicStore(&counts[k], start);
}

// Each robot into its bucket (in scheduler order; the gather sorts).
@compute @workgroup_size(64)
fn scatter(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = flat_index(id, groups);
    if k >= params.batch * params.robots {
        return;
    }
    let b = k / params.robots;
    let slot = atomicAdd(&counts[b * params.table + bucket[k]], 1u);
    sorted[b * params.robots + slot] = k % params.robots;
}

// Robot k's neighbours: every robot of the buckets around its cell (each bucket once) within
// the radius, up to `capacity` of them in its list, sorted by index; `found` counts them all.
@compute @workgroup_size(64)
fn gather(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = flat_index(id, groups);
    if k >= params.batch * params.robots {
        return;
    }
    let b = k / params.robots;
    let i = k % params.robots;
    let x = position(b, i);
    let home = cell_of(x);
    var near: array<u32, 27>;
    var count = 0u;
    let reach = vec3<i32>(1, 1, select(0, 1, params.dim == 3u));
    for (var dz = -reach.z; dz <= reach.z; dz++) {
        for (var dy = -1; dy <= 1; dy++) {
            for (var dx = -1; dx <= 1; dx++) {
                let key = hash(home + vec3<i32>(dx, dy, dz));
                // Insert in order, skipping a bucket already listed.
                var at = count;
                var seen = false;
                for (var e = 0u; e < count; e++) {
                    seen = seen || near[e] == key;
                }
                if !seen {
                    while at > 0u && near[at - 1u] > key {
                        near[at] = near[at - 1u];
                        at--;
                    }
                    near[at] = key;
                    count++;
                }
            }
        }
    }
    let list = k * params.capacity;
    var n = 0u;
    for (var e = 0u; e < count; e++) {
        let slot = b * params.table + near[e];
        let end = atomicLoad(&counts[slot]); // after the scatter: this bucket's end
        for (var s = starts[slot]; s < end; s++) {
            let j = sorted[b * params.robots + s];
            let r = x - position(b, j);
            if j != i && dot(r, r) < params.radius2 {
                if n < params.capacity {
                    // Insertion by index.
                    var at = n;
                    while at > 0u && lists[list + at - 1u] > j {
                        lists[list + at] = lists[list + at - 1u];
                        at--;
                    }
                    lists[list + at] = j;
                }
                n++;
            }
        }
    }
    found[k] = n;
    if n > params.capacity {
        overflow[k] = max(overflow[k], n);
    }
}
