// One pair of the neighbour collision (SPEC §3.2.1) as one of its robots sees it, for the
// stages that bind `params`, `pairs` (the neighbour collision's leaf after the listed pairs),
// `positions` and `velocities`; robot i's list is neighbour_lists.wgsl's.
// The pair's geometry is the lower-numbered robot's, mirrored for the other (n → −n, ṙ → −ṙ),
// so both ends of a pair see the same bits. The caller loads the leaf, robot i's state and
// its list's start once for all its neighbours (llvmpipe does not hoist them out of the loop);
// the neighbour's state is read by robot_state.wgsl.
// CPU twin: `contribution` in src/batch/cpu/neighbours.rs.
#import neighbour_lists
#import pair
#import pair_leaf
#import robot_state

// Robot i's side of the pair with its list entry j: the force on i, the metric weight μ along
// n (the unit vector from j to i), and i's share of the pair's energy (the kinetic share of
// its copy in the forest; the potential, and centrally the whole energy, to the lower robot).
struct NeighbourTerm {
    j: u32,
    f: vec3<real>,
    mu: real,
    n: vec3<real>,
    energy: real,
}

// What robot i's loop over its neighbour pairs in copy b needs, loaded once: the collision
// leaf, i's state, and its list's start and length.
struct Neighbourhood {
    leaf: PairLeaf,
    x: vec3<real>,
    v: vec3<real>,
    list: u32,
    count: u32,
}

fn neighbourhood(b: u32, i: u32, x: vec3<real>, v: vec3<real>) -> Neighbourhood {
    return Neighbourhood(pair_leaf(b, params.pairs), x, v, neighbour_list(b, i), neighbour_count(b, i));
}

// Robot i's term of the e-th pair of its neighbourhood.
fn neighbour_term_at(n: Neighbourhood, b: u32, i: u32, e: u32, forest: bool) -> NeighbourTerm {
    return neighbour_term(n.leaf, b, i, n.x, n.v, neighbour_entry(n.list + e), forest);
}

// The safety distance of pair (i, j): the leaf's `safety`, or r_i + r_j where the pairs take
// their robots' radii (params.sized_taper > 0; the entry file binds `radii`).
fn pair_safety(safety: real, i: u32, j: u32) -> real {
    return select(safety, radii[i] + radii[j], params.sized_taper > 0.0);
}

// The leaf of pair (i, j): `base`, the collision's one leaf, or with its own scale r_i + r_j and taper, of the same
// cutoff and width in metres (CPU twin: `NeighbourCollision::pair`, `Taper::new`).
fn pair_leaf_of(base: PairLeaf, i: u32, j: u32) -> PairLeaf {
    if params.sized_taper == 0.0 {
        return base;
    }
    var leaf = base;
    let s = radii[i] + radii[j];
    leaf.scale = s;
    leaf.taper_end = params.cutoff / s - 1.0;
    leaf.taper_width = params.sized_taper / s;
    return leaf;
}

// Whether a list entry at r = x_i − x_j, ṙ = v_i − v_j can act on its robot: within the cutoff
// (a relative 1e-6 wider), or beyond it where the gyroscopic force's anticipatory weight can be
// non-zero; the others add exact zeros, and take the zero term. CPU twin: `Sweep::acts_in`.
fn neighbour_acts(base: PairLeaf, r: vec3<real>, rd: vec3<real>) -> bool {
    let rho2 = dot(r, r);
    let within = params.cutoff * (1.0 + 1e-6);
    if rho2 < within * within {
        return true;
    }
    return anticipating(base) && rho2 < base.reach * base.reach && anticipation_may_act(base, rho2, -dot(r, rd), dot(rd, rd));
}

// Robot i's term of its pair with neighbour j, i at xi with velocity vi.
fn neighbour_term(base: PairLeaf, b: u32, i: u32, xi: vec3<real>, vi: vec3<real>, j: u32, forest: bool) -> NeighbourTerm {
    let leaf = pair_leaf_of(base, i, j);
    let low = i < j;
    let xj = robot_state(true, b, j);
    let vj = robot_state(false, b, j);
    var out: NeighbourTerm;
    out.j = j;
    if !neighbour_acts(base, xi - xj, vi - vj) {
        return out;
    }
    let va = select(vj, vi, low);
    let vc = select(vi, vj, low);
    let s = leaf.scale;
    let g = geometry(select(xj, xi, low) - select(xi, xj, low), va - vc, s, leaf.offset);
    let sign = select(real(-1.0), real(1.0), low);
    out.n = g.n * sign;
    if forest {
        let v = select(vc, va, low);
        let zd = own_rate(g, out.n, v, s);
        let t = pair_terms(leaf, g.z, zd);
        let fm = force_and_metric(t, zd, g.zd);
        out.f = out.n * ((fm.x - fm.y * own_curvature(g, out.n, g.rd * sign, v, s)) / s);
        out.mu = fm.y / (s * s);
        out.energy = 0.5 * t.g * zd * zd + select(0.0, t.phi, low);
    } else {
        let t = pair_terms(leaf, g.z, g.zd);
        let fm = force_and_metric(t, g.zd, g.zd);
        out.f = out.n * ((fm.x - fm.y * g.curvature) / s);
        out.mu = fm.y / (s * s);
        out.energy = select(0.0, 0.5 * t.g * g.zd * g.zd + t.phi, low);
    }
    // The workless gyroscopic pair force (§3.2.3), from the lower robot's side.
    out.f += gyroscopic_force(leaf, g) * sign;
    return out;
}
