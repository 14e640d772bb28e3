//! Neighbour search for collision avoidance with a cutoff (SPEC §3.2.1): every pair of robots
//! closer than a search radius, in time linear in the swarm.
//!
//! Space is cut into cubic cells no smaller than the radius, so a robot's neighbours lie in the
//! `3^d` cells around its own. Cells are hashed into a table of about `2N` buckets, so robots
//! anywhere (far outside the initial bounds, all in one cell) fit the same memory; robots of two
//! cells that share a bucket are told apart by the distance test. Robots are counting-sorted by
//! bucket in index order, each robot gathers the robots of the buckets around it, and its list
//! is sorted by index. The lists are a function of the positions alone: neither the thread
//! count nor scheduling changes them, nor the order in which a robot's neighbours are summed.

use nalgebra::SVector;
use rayon::prelude::*;

use crate::real::Real;

/// The search radius exceeds the cutoff by this fraction, so that a pair whose leaf is not
/// exactly zero is never missed because its distance was rounded (in `f32` too); pairs found
/// between the cutoff and the radius have zero leaves.
pub const SEARCH_MARGIN: f64 = 1e-5;

/// Robots handed to one task.
const CHUNK: usize = 256;

/// Each robot's neighbours, ascending: robot `i`'s are `indices[offsets[i]..offsets[i + 1]]`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct NeighbourLists {
    /// `N + 1` starts.
    pub offsets: Vec<u32>,
    /// Neighbour indices.
    pub indices: Vec<u32>,
}

impl NeighbourLists {
    /// Robot `i`'s neighbours, ascending.
    pub fn of(&self, i: usize) -> &[u32] {
        &self.indices[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// The number of robots.
    pub fn robots(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// The most neighbours of one robot.
    pub fn max(&self) -> usize {
        self.offsets.windows(2).map(|w| (w[1] - w[0]) as usize).max().unwrap_or(0)
    }

    /// The mean number of neighbours per robot.
    pub fn mean(&self) -> f64 {
        self.indices.len() as f64 / self.robots().max(1) as f64
    }

    /// Calls `f(i, row_i, a_i, b_i)` for every robot in parallel, `row_i` robot `i`'s part of
    /// `rows` (one entry per neighbour, as `indices`), `a_i` and `b_i` its entries of `a` and
    /// `b` (one per robot), in chunks of robots of fixed size.
    pub fn par_rows_mut<R: Send, A: Send, B: Send>(
        &self,
        rows: &mut [R],
        a: &mut [A],
        b: &mut [B],
        f: impl Fn(usize, &mut [R], &mut A, &mut B) + Sync,
    ) {
        let n = self.robots();
        let mut spans = Vec::with_capacity(n.div_ceil(CHUNK));
        let mut rest = rows;
        for ((start, a), b) in (0..n).step_by(CHUNK).zip(a.chunks_mut(CHUNK)).zip(b.chunks_mut(CHUNK)) {
            let end = (start + CHUNK).min(n);
            let (head, tail) = rest.split_at_mut((self.offsets[end] - self.offsets[start]) as usize);
            spans.push((start, head, a, b));
            rest = tail;
        }
        spans.into_par_iter().for_each(|(start, span, a, b)| {
            let base = self.offsets[start] as usize;
            for (k, (a, b)) in a.iter_mut().zip(b.iter_mut()).enumerate() {
                let i = start + k;
                f(i, &mut span[self.offsets[i] as usize - base..self.offsets[i + 1] as usize - base], a, b);
            }
        });
    }

    /// Every pair `(i, j)`, `i < j`, in order.
    pub fn pairs(&self) -> impl Iterator<Item = [usize; 2]> + '_ {
        (0..self.robots()).flat_map(move |i| self.of(i).iter().map(move |&j| [i, j as usize]).filter(|p| p[0] < p[1]))
    }
}

/// A reusable neighbour search of one radius (its buffers grow to the swarm once and are
/// kept).
#[derive(Debug, Clone)]
pub struct NeighbourSearch {
    radius: f64,
    cell: f64,
    /// Each robot's bucket.
    bucket: Vec<u32>,
    /// Where each bucket's robots start in `sorted`, `[table + 1]`.
    starts: Vec<u32>,
    /// The next free place of each bucket while sorting.
    next: Vec<u32>,
    /// Robots by bucket.
    sorted: Vec<u32>,
}

/// The bucket of a cell in a table of `mask + 1` buckets (a power of two).
fn hash(cell: [i64; 3], mask: u64) -> u32 {
    let h = (cell[0] as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (cell[1] as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
        ^ (cell[2] as u64).wrapping_mul(0x1656_67B1_9E37_79F9);
    ((h ^ (h >> 29)) & mask) as u32
}

impl NeighbourSearch {
    /// A search for the pairs closer than `cutoff` (widened by [`SEARCH_MARGIN`]).
    pub fn new(cutoff: f64) -> Self {
        let radius = cutoff * (1.0 + SEARCH_MARGIN);
        // Cells a little larger than the radius: a pair within it never spans more than one
        // cell boundary per axis, even with `x / cell` rounded.
        Self {
            radius,
            cell: radius * (1.0 + 1e-6),
            bucket: Vec::new(),
            starts: Vec::new(),
            next: Vec::new(),
            sorted: Vec::new(),
        }
    }

    /// The search radius.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The side of its cells.
    pub fn cell(&self) -> f64 {
        self.cell
    }

    fn cell_of<T: Real, const D: usize>(&self, x: &SVector<T, D>) -> [i64; 3] {
        let mut c = [0i64; 3];
        for (k, c) in c.iter_mut().enumerate().take(D) {
            // Saturating: a robot at 10¹⁸ cells is still somewhere (its pairs are checked by
            // distance like any other).
            *c = (x[k].to_f64() / self.cell).floor() as i64;
        }
        c
    }

    /// Every robot's neighbours among `x` (one batch copy): the robots `j ≠ i` with
    /// `|x_i − x_j|² < radius²` (computed in `T`), ascending, into `lists`.
    pub fn search<T: Real, const D: usize>(&mut self, x: &[SVector<T, D>], lists: &mut NeighbourLists) {
        self.search_with_near(x, lists, None);
    }

    /// [`NeighbourSearch::search`], and where `near` is `(below2, out)`, the entries of each
    /// list closer than `ρ² = below2` too (the same `|x_i − x_j|²`), in list order, into `out`.
    pub fn search_with_near<T: Real, const D: usize>(
        &mut self,
        x: &[SVector<T, D>],
        lists: &mut NeighbourLists,
        near: Option<(T, &mut NeighbourLists)>,
    ) {
        let n = x.len();
        let table = (2 * n).next_power_of_two().max(2);
        let mask = table as u64 - 1;
        self.sort_by_bucket(x, table, mask);
        // The positions in bucket order, so that each bucket's candidates are read in a row.
        let by_bucket: Vec<SVector<T, D>> =
            self.sorted.par_iter().with_min_len(CHUNK).map(|&j| x[j as usize]).collect();
        let radius2 = T::of(self.radius * self.radius);
        let below2 = near.as_ref().map(|(below2, _)| *below2);
        let this = &*self;
        // One gather per robot, chunk by chunk in parallel: each list sorted by index, each entry
        // keyed `2 j + near` so that one sort of integers orders both lists; the chunks are then
        // joined in order, so the lists do not depend on the threads. Each chunk's rows are
        // reserved at a quarter more than the last build's mean, so that they seldom grow.
        let chunks = n.div_ceil(CHUNK);
        let reserve = |rows: &NeighbourLists| rows.indices.len() / chunks.max(1) * 5 / 4;
        let (all, near_entries) = (reserve(lists), near.as_ref().map_or(0, |(_, out)| reserve(out)));
        let parts: Vec<Part> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                let mut part = Part::with_capacity(all, near_entries);
                for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    part.found.clear();
                    this.gather(x, &by_bucket, i, mask, radius2, |j, rho2| {
                        part.found.push(2 * j as u64 + below2.is_some_and(|below2| rho2 < below2) as u64)
                    });
                    part.found.sort_unstable();
                    part.all.push(part.found.iter().map(|&key| (key / 2) as u32));
                    if below2.is_some() {
                        part.near.push(part.found.iter().filter(|&&key| key % 2 == 1).map(|&key| (key / 2) as u32));
                    }
                }
                part
            })
            .collect();
        join(parts.iter().map(|p| &p.all), lists);
        if let Some((_, out)) = near {
            join(parts.iter().map(|p| &p.near), out);
        }
    }

    /// Buckets every robot of `x` and counting-sorts the robots by bucket, in index order
    /// within a bucket.
    fn sort_by_bucket<T: Real, const D: usize>(&mut self, x: &[SVector<T, D>], table: usize, mask: u64) {
        let n = x.len();
        let mut bucket = std::mem::take(&mut self.bucket);
        bucket.resize(n, 0);
        let this = &*self;
        bucket.par_iter_mut().with_min_len(CHUNK).enumerate().for_each(|(i, b)| *b = hash(this.cell_of(&x[i]), mask));
        self.starts.clear();
        self.starts.resize(table + 1, 0);
        for &b in &bucket {
            self.starts[b as usize + 1] += 1;
        }
        for k in 0..table {
            self.starts[k + 1] += self.starts[k];
        }
        self.sorted.resize(n, 0);
        self.next.clone_from(&self.starts);
        for (i, &b) in bucket.iter().enumerate() {
            self.sorted[self.next[b as usize] as usize] = i as u32;
            self.next[b as usize] += 1;
        }
        self.bucket = bucket;
    }

    /// Calls `found(j, ρ²)` for every robot `j ≠ i` within the radius of robot `i`, bucket by
    /// bucket (each bucket once, however many of the surrounding cells hash to it).
    fn gather<T: Real, const D: usize>(
        &self,
        x: &[SVector<T, D>],
        by_bucket: &[SVector<T, D>],
        i: usize,
        mask: u64,
        radius2: T,
        mut found: impl FnMut(u32, T),
    ) {
        let home = self.cell_of(&x[i]);
        let mut buckets = [0u32; 27];
        let mut count = 0;
        let span = |k: usize| if k < D { -1..=1 } else { 0..=0 };
        for dx in span(0) {
            for dy in span(1) {
                for dz in span(2) {
                    let cell = [home[0].saturating_add(dx), home[1].saturating_add(dy), home[2].saturating_add(dz)];
                    buckets[count] = hash(cell, mask);
                    count += 1;
                }
            }
        }
        let buckets = &mut buckets[..count];
        buckets.sort_unstable();
        let mut previous = None;
        for &b in buckets.iter() {
            if previous == Some(b) {
                continue;
            }
            previous = Some(b);
            let span = self.starts[b as usize] as usize..self.starts[b as usize + 1] as usize;
            for (&j, xj) in self.sorted[span.clone()].iter().zip(&by_bucket[span]) {
                let rho2 = (x[i] - xj).norm_squared();
                if j as usize != i && rho2 < radius2 {
                    found(j, rho2);
                }
            }
        }
    }
}

/// A chunk of robots' lists: each robot's count and, one after the other, their entries.
struct Rows {
    counts: Vec<u32>,
    indices: Vec<u32>,
}

impl Rows {
    /// One robot's row.
    fn push(&mut self, row: impl Iterator<Item = u32>) {
        let before = self.indices.len();
        self.indices.extend(row);
        self.counts.push((self.indices.len() - before) as u32);
    }
}

/// A chunk's lists and their near entries, and one robot's neighbours as they are found (each
/// `2 j + near`).
struct Part {
    all: Rows,
    near: Rows,
    found: Vec<u64>,
}

impl Part {
    fn with_capacity(all: usize, near: usize) -> Self {
        let rows = |entries| Rows { counts: Vec::with_capacity(CHUNK), indices: Vec::with_capacity(entries) };
        Self { all: rows(all), near: rows(near), found: Vec::new() }
    }
}

/// Chunks' rows joined, in order, into lists: one robot's row after another.
fn join<'a>(chunks: impl Iterator<Item = &'a Rows> + Clone, out: &mut NeighbourLists) {
    out.offsets.clear();
    out.indices.clear();
    out.offsets.push(0);
    let mut end = 0;
    for rows in chunks.clone() {
        out.offsets.extend(rows.counts.iter().map(|&c| {
            end += c;
            end
        }));
    }
    out.indices.reserve(end as usize);
    for rows in chunks {
        out.indices.extend_from_slice(&rows.indices);
    }
}

/// The same lists by comparing every pair (for tests and tiny teams): `O(N²)`.
pub fn brute_force<T: Real, const D: usize>(x: &[SVector<T, D>], cutoff: f64) -> NeighbourLists {
    let radius = NeighbourSearch::new(cutoff).radius;
    let radius2 = T::of(radius * radius);
    let mut lists = NeighbourLists { offsets: vec![0], indices: Vec::new() };
    for i in 0..x.len() {
        for j in 0..x.len() {
            if j != i && (x[i] - x[j]).norm_squared() < radius2 {
                lists.indices.push(j as u32);
            }
        }
        lists.offsets.push(lists.indices.len() as u32);
    }
    lists
}
