// The neighbour search on the GPU (SPEC §3.2.1; CPU twin: src/neighbours.rs): each copy's
// robots hashed by cell into a table of `table` buckets (N rounded up to whole scan blocks),
// counted with integer atomics, the counts scanned in place into bucket starts, the robots
// scattered into their buckets; each robot's neighbours gathered from the 3^d buckets around
// its cell and counted, the counts scanned in place into list starts (the same scan), and the
// gather run again to write each robot's list, sorted by index, into its copy's room for
// `capacity` entries. Lists that do not fit are recorded in `totals`, which the host turns
// into an error naming the robot (and from whose pairs it grows the room between runs of
// steps). The scatter's order within a bucket depends on the scheduler; the sorted lists do
// not. Nothing is stored per robot but its place in `sorted` and its list's start. After the
// scalar's prelude, common.wgsl and mulhilo.wgsl.
#import mulhilo

struct SearchParams {
    robots: u32,
    batch: u32,
    dim: u32,
    table: u32,
    capacity: u32,     // list entries per copy
    blocks: u32,       // scan blocks of a copy's buckets, SCAN_BLOCK each
    robot_blocks: u32, // scan blocks of a copy's robots
    pad: u32,
    cell: real,
    radius2: real,
}

@group(0) @binding(0) var<uniform> params: SearchParams;
@group(0) @binding(1) var<storage, read> positions: array<real>; // [d][B][N]
// `counts` holds each bucket's robots, then (scanned in place) where the bucket starts in
// `sorted`, then (after the scatter's claims) where it ends: bucket s of a copy spans
// [end of s − 1, end of s). `list_starts` holds each robot's neighbours, then (scanned in
// place) where its list starts in its copy's, with the copy's pairs after its last robot's:
// robot i's list spans [list_starts[i], list_starts[i + 1]).
@group(0) @binding(2) var<storage, read_write> counts: array<atomic<u32>>; // [B][table]
@group(0) @binding(3) var<storage, read_write> block_sums: array<u32>; // [B][blocks], then [B][robot_blocks]
@group(0) @binding(4) var<storage, read_write> sorted: array<u32>; // [B][N]
@group(0) @binding(5) var<storage, read_write> lists: array<u32>; // [B][capacity]
@group(0) @binding(6) var<storage, read_write> list_starts: array<u32>; // [B][N + 1]
@group(0) @binding(7) var<storage, read_write> totals: array<u32>; // [B][3]: pairs; the first overflow's pairs, robot

const SCAN_THREADS: u32 = 256u;
const SCAN_BLOCK: u32 = 1024u; // four entries per thread
// What a scan scans: the buckets' counts into their starts, or the robots' neighbour counts
// into their lists' starts.
const BUCKETS: u32 = 0u;
const ROBOTS: u32 = 1u;

fn position(b: u32, i: u32) -> vec3<real> {
    let stride = params.batch * params.robots;
    let at = b * params.robots + i;
    var p = vec3<real>(positions[at], positions[stride + at], 0.0);
    if params.dim == 3u {
        p.z = positions[2u * stride + at];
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

// A cell's bucket: its hash h in [0, 2^32) mapped to [0, table) as ⌊h table / 2^32⌋, the high
// word of their product (mulhilo.wgsl), without the integer division llvmpipe does lane by lane.
fn hash(c: vec3<i32>) -> u32 {
    var h = (bitcast<u32>(c.x) * 0x9E3779B1u) ^ (bitcast<u32>(c.y) * 0x85EBCA77u) ^ (bitcast<u32>(c.z) * 0xC2B2AE3Du);
    h = h ^ (h >> 15u);
    return mulhilo(h, params.table).x;
}

// Robot i's bucket in copy b (computed where needed rather than stored).
fn bucket_of(b: u32, i: u32) -> u32 {
    return hash(cell_of(position(b, i)));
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
    atomicAdd(&counts[b * params.table + bucket_of(b, k % params.robots)], 1u);
}

// A copy's entries in a scan of `what`, its scan blocks, and where its block totals are.
fn scan_len(what: u32) -> u32 {
    return select(params.robots + 1u, params.table, what == BUCKETS);
}

fn scan_blocks_of(what: u32) -> u32 {
    return select(params.robot_blocks, params.blocks, what == BUCKETS);
}

fn block_base(what: u32, b: u32) -> u32 {
    return select(params.batch * params.blocks + b * params.robot_blocks, b * params.blocks, what == BUCKETS);
}

// Entry k of a scan, which it scans in place.
fn scan_value(what: u32, k: u32) -> u32 {
    if what == BUCKETS {
        return atomicLoad(&counts[k]);
    }
    return list_starts[k];
}

fn set_start(what: u32, k: u32, start: u32) {
    if what == BUCKETS {
        atomicStore(&counts[k], start);
    } else {
        list_starts[k] = start;
    }
}

var<workgroup> scan: array<u32, 256>;

// Exclusive scan of block g of copy b's entries of `what`, its total into `block_sums`.
fn scan_block(what: u32, t: u32, g: u32, b: u32) {
    let len = scan_len(what);
    let base = b * len + g * SCAN_BLOCK + t * 4u;
    var values = array<u32, 4>(0u, 0u, 0u, 0u);
    var sum = 0u;
    for (var e = 0u; e < 4u; e++) {
        if g * SCAN_BLOCK + t * 4u + e < len {
            values[e] = scan_value(what, base + e);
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
        if g * SCAN_BLOCK + t * 4u + e < len {
            set_start(what, base + e, running);
        }
        running += values[e];
    }
    if t == SCAN_THREADS - 1u {
        block_sums[block_base(what, b) + g] = scan[t];
    }
}

// Exclusive scan of copy b's block totals of `what`, in order, by one thread.
fn scan_totals_of(what: u32, b: u32) {
    let base = block_base(what, b);
    var running = 0u;
    for (var g = 0u; g < scan_blocks_of(what); g++) {
        let total = block_sums[base + g];
        block_sums[base + g] = running;
        running += total;
    }
}

// Adds entry k's block offset to its start (a bucket's start is its scatter's cursor).
fn scan_apply_of(what: u32, k: u32) {
    let len = scan_len(what);
    if k >= params.batch * len {
        return;
    }
    set_start(what, k, scan_value(what, k) + block_sums[block_base(what, k / len) + (k % len) / SCAN_BLOCK]);
}

@compute @workgroup_size(256)
fn scan_blocks(@builtin(local_invocation_id) local: vec3<u32>, @builtin(workgroup_id) group: vec3<u32>) {
    scan_block(BUCKETS, local.x, group.x, group.y);
}

@compute @workgroup_size(1)
fn scan_totals(@builtin(workgroup_id) group: vec3<u32>) {
    scan_totals_of(BUCKETS, group.x);
}

@compute @workgroup_size(64)
fn scan_apply(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    scan_apply_of(BUCKETS, flat_index(id, groups));
}

@compute @workgroup_size(256)
fn scan_list_blocks(@builtin(local_invocation_id) local: vec3<u32>, @builtin(workgroup_id) group: vec3<u32>) {
    scan_block(ROBOTS, local.x, group.x, group.y);
}

@compute @workgroup_size(1)
fn scan_list_totals(@builtin(workgroup_id) group: vec3<u32>) {
    scan_totals_of(ROBOTS, group.x);
}

@compute @workgroup_size(64)
fn scan_list_apply(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    scan_apply_of(ROBOTS, flat_index(id, groups));
}

// Each robot into its bucket (in scheduler order; the lists are sorted).
@compute @workgroup_size(64)
fn scatter(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = flat_index(id, groups);
    if k >= params.batch * params.robots {
        return;
    }
    let b = k / params.robots;
    let slot = atomicAdd(&counts[b * params.table + bucket_of(b, k % params.robots)], 1u);
    sorted[b * params.robots + slot] = k % params.robots;
}

// The offset of the cell-th of the 3^d cells around a cell (x fastest, then y, then z).
fn around(cell: i32) -> vec3<i32> {
    return vec3<i32>(cell % 3 - 1, (cell / 3) % 3 - 1, select(0, cell / 9 - 1, params.dim == 3u));
}

// Robot k's neighbours: every robot of the buckets around its cell (each bucket once) within
// the radius. Counted (`fill` false), or written to its list sorted by index, where the
// copy's lists have room for it.
fn visit(k: u32, fill: bool) -> u32 {
    let b = k / params.robots;
    let i = k % params.robots;
    let x = position(b, i);
    let home = cell_of(x);
    let cells = select(9, 27, params.dim == 3u);
    // Robot i's list spans [list_starts[k + b], list_starts[k + b + 1]) once scanned.
    var start = 0u;
    var writes = false;
    if fill {
        start = list_starts[k + b];
        writes = list_starts[k + b + 1u] <= params.capacity;
    }
    let list = b * params.capacity + start;
    var n = 0u;
    for (var cell = 0; cell < cells; cell++) {
        let key = hash(home + around(cell));
        // Each bucket once: skipped where an earlier cell hashes to it.
        var seen = false;
        for (var earlier = 0; earlier < cell; earlier++) {
            seen = seen || hash(home + around(earlier)) == key;
        }
        if seen {
            continue;
        }
        let slot = b * params.table + key;
        // After the scatter, each bucket's end; the one before it ends where it starts.
        let end = atomicLoad(&counts[slot]);
        var begin = 0u;
        if key > 0u {
            begin = atomicLoad(&counts[slot - 1u]);
        }
        for (var s = begin; s < end; s++) {
            let j = sorted[b * params.robots + s];
            let r = x - position(b, j);
            if j != i && dot(r, r) < params.radius2 {
                if writes {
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
    return n;
}

@compute @workgroup_size(64)
fn count_neighbours(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = flat_index(id, groups);
    if k < params.batch * params.robots {
        // Robot i of copy b at b (N + 1) + i; after the copy's last robot, 0 (scanned into
        // the copy's pairs).
        let b = k / params.robots;
        list_starts[k + b] = visit(k, false);
        if k % params.robots == params.robots - 1u {
            list_starts[k + b + 1u] = 0u;
        }
    }
}

// Fills the lists; the copy's last robot records the copy's pairs and, the first time they
// did not fit, the pairs and the robot whose list did not.
@compute @workgroup_size(64)
fn fill_lists(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let k = flat_index(id, groups);
    if k >= params.batch * params.robots {
        return;
    }
    visit(k, true);
    let b = k / params.robots;
    let total = list_starts[k + b + 1u];
    if k % params.robots == params.robots - 1u {
        totals[3u * b] = total;
    }
    if k % params.robots == params.robots - 1u && total > params.capacity && totals[3u * b + 1u] == 0u {
        // The last robot whose list starts within the room.
        var low = 0u;
        var high = params.robots - 1u;
        while low < high {
            let mid = (low + high + 1u) / 2u;
            if list_starts[b * (params.robots + 1u) + mid] <= params.capacity {
                low = mid;
            } else {
                high = mid - 1u;
            }
        }
        totals[3u * b + 1u] = total;
        totals[3u * b + 2u] = low;
    }
}
