//! The batched pipeline on the CPU: the same layout, slots and passes as the GPU, with
//! fixed-size vectors (`d` a const generic), no allocation inside a step, and multi-threaded
//! with rayon over leaves and robots. Every sum has a fixed order, so results are bit-identical
//! whatever the thread count.
//!
//! Generic over the scalar: in `f64` it is the fast CPU backend (`--backend cpu`), which agrees
//! with the exact reference to rounding; in `f32` it is the GPU's CPU twin, which the
//! stage-by-stage tests compare with the shaders.

mod cg;
mod evaluate;
mod goals;
mod headings;
mod integrate;
mod metrics;
mod neighbours;
mod pair_table;
mod precondition;
mod reduce;
mod resolve;
mod unary;
mod unary_table;

use nalgebra::{SMatrix, SVector};
use rayon::prelude::*;

use super::backend::{BatchBackend, CgReport, InspectableBackend, StageBuffers, ROBOT_RMP, SLOT};
use super::layout::{BatchLayout, GoalPath, ENTRY_UNARY};
use super::params::{Clock, RunParams};
use super::report::{CopyTally, Tallies};
use super::schedule::Pass;
use crate::error::{Error, Result};
use crate::real::Real;
use crate::run::Backend;

/// Robots or leaves handed to one task: large enough to amortize scheduling, and fixed, so
/// that chunked sums do not depend on the thread count.
pub(crate) const CHUNK: usize = 256;

/// The most copies of `layout`'s team whose every pass is one chunk of [`CHUNK`]: one thread
/// steps them with no hand-off between passes (at least one copy).
pub fn copies_per_task(layout: &BatchLayout) -> usize {
    (CHUNK / layout.robots.max(layout.pairs.len()).max(1)).max(1)
}

/// One leaf's pullback (flat form: [`SLOT`]): the force on each end, the metric weights along
/// `n` for each end, and the isotropic part `λ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slot<T: crate::real::Lanes, const D: usize> {
    /// `f_a`, `f_b`.
    pub f: [SVector<T, D>; 2],
    /// `μ_a`, `μ_b`.
    pub mu: [T; 2],
    /// `λ`.
    pub lambda: T,
    /// `n`.
    pub n: SVector<T, D>,
}

impl<T: Real, const D: usize> Default for Slot<T, D> {
    fn default() -> Self {
        Self { f: [SVector::zeros(); 2], mu: [T::zero(); 2], lambda: T::zero(), n: SVector::zeros() }
    }
}

/// One robot's RMP after the reduction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotRmp<T: Real, const D: usize> {
    /// `f_i`.
    pub f: SVector<T, D>,
    /// `M_i`.
    pub m: SMatrix<T, D, D>,
}

/// A copy's metrics, accumulated at every observation.
#[derive(Debug, Clone, Copy)]
struct CopyMetrics<T> {
    min_distance: T,
    edge_max: T,
    edge_sum: T,
    edge_final: T,
    observations: u32,
    first_collision: Option<u32>,
    goals_reached: Option<u32>,
}

/// A copy's Lyapunov monitor.
#[derive(Debug, Clone, Copy, Default)]
struct Monitor<T> {
    initial: Option<T>,
    last: Option<T>,
    max_increase: Option<T>,
}

/// Where a copy's conjugate gradients are, or how one solve ended.
#[derive(Debug, Clone, Copy, Default)]
struct CgState<T> {
    rz: T,
    rr: T,
    ff: T,
    iterations: u32,
    converged: bool,
    /// The Lanczos estimate `κ̂` of the preconditioned root metric's condition number.
    condition: T,
    /// The robot with the largest acceleration in the answer.
    robot: u32,
    /// The answer's final `|f − M a| / |f|`, in f64 (`T` could underflow its square).
    residual: f64,
}

impl<T: Real> CgState<T> {
    /// The solve's error bound (SPEC §4.2) with the evaluation's rounding `epsilon`.
    fn bound(&self, epsilon: f64) -> f64 {
        CgReport::bound(self.converged, self.residual, self.condition.to_f64(), epsilon)
    }
}

/// The worst centralized solve of each copy since the run was configured (the largest
/// error bound), and the most rounds any solve took.
#[derive(Debug, Clone, Copy, Default)]
struct CgWorst<T> {
    solve: Option<CgState<T>>,
    rounds: u32,
}

/// The batched pipeline on the CPU for `d = D`, in scalar `T`.
pub struct CpuBatch<T: Real, const D: usize> {
    layout: BatchLayout,
    run: RunParams,
    knots: Vec<T>,
    /// Unary leaves with a cycling goal, and the members of each group.
    cycle_goals: Vec<usize>,
    groups: Vec<Vec<usize>>,
    x: Vec<SVector<T, D>>,
    /// The positions the leaves see in this evaluation, with sensing noise (else empty), and
    /// the noise of the step it was drawn for.
    sensed: Vec<SVector<T, D>>,
    noise: (Vec<SVector<T, D>>, Option<u32>),
    v: Vec<SVector<T, D>>,
    a: Vec<SVector<T, D>>,
    slots: Vec<Slot<T, D>>,
    /// The pair leaves in compact form: one table for every copy, or one per copy where copies
    /// have leaves of their own.
    pair_tables: Vec<pair_table::PairTable>,
    /// The unary leaves in compact form, the same way.
    unary_tables: Vec<unary_table::UnaryTable>,
    /// The leaf energies (kinetic plus potential) at the last step's start, the monitor on:
    /// summed per chunk of each copy's pair slots `[B][chunks]`, and per robot over its unary
    /// leaves `[B][N]`.
    pair_energy: Vec<T>,
    robot_energy: Vec<T>,
    rmps: Vec<RobotRmp<T, D>>,
    singular: Vec<bool>,
    start: Vec<[SVector<T, D>; 2]>,
    sums: Vec<[SVector<T, D>; 2]>,
    limited: Vec<bool>,
    /// Each robot's `(θ, v, ω)`, copy-major like `x` (zeros for robots without a heading);
    /// empty where no robot has one.
    headings: Vec<[T; 3]>,
    /// RK4's start and sums of each look-ahead robot's `(θ, ω)`: `[θ₀, ω₀, Σθ, Σω]`, copy-major;
    /// empty where no robot is a look-ahead robot.
    turns: Vec<[T; 4]>,
    cycle_current: Vec<u32>,
    arrived: Vec<bool>,
    advances: Vec<u32>,
    clock: Clock,
    metrics: Vec<CopyMetrics<T>>,
    collided: Vec<bool>,
    previous: Vec<SVector<T, D>>,
    jerk: Vec<T>,
    monitors: Vec<Monitor<T>>,
    cg: Vec<CgWorst<T>>,
    work: cg::Work<T, D>,
    /// Collision avoidance on every pair within a cutoff (SPEC §3.2.1), if the layout has it.
    neighbourhood: Option<neighbours::Neighbourhood<T, D>>,
    /// Whether the pair leaves take the vector path where they can (`f64` runs of one leaf):
    /// on unless `SWARM_RMP_SIMD=off`; the scalar path gives the same bits.
    vector: bool,
}

/// Whether the environment leaves the vector path on: `SWARM_RMP_SIMD=off` turns it off.
fn vector_path() -> bool {
    std::env::var("SWARM_RMP_SIMD").map_or(true, |v| v != "off")
}

/// Opens the CPU pipeline in scalar `T` on `layout`, for its dimension.
pub fn open<T: Real>(layout: BatchLayout) -> Result<Box<dyn BatchBackend>> {
    Ok(open_inspectable::<T>(layout)?)
}

/// [`open`], with the stage buffers a test reads and replaces ([`StageBuffers`]).
pub fn open_inspectable<T: Real>(layout: BatchLayout) -> Result<Box<dyn InspectableBackend>> {
    opened::<T>(layout, vector_path())
}

/// [`open`] with the vector path on or off whatever the environment says (the test that
/// compares the two paths bit for bit).
pub fn open_with_vector_path<T: Real>(layout: BatchLayout, vector: bool) -> Result<Box<dyn BatchBackend>> {
    Ok(opened::<T>(layout, vector)?)
}

fn opened<T: Real>(layout: BatchLayout, vector: bool) -> Result<Box<dyn InspectableBackend>> {
    match layout.dim {
        2 => Ok(Box::new(CpuBatch::<T, 2> { vector, ..CpuBatch::new(layout)? })),
        3 => Ok(Box::new(CpuBatch::<T, 3> { vector, ..CpuBatch::new(layout)? })),
        d => {
            Err(Error::Invalid { what: "batched layout".into(), message: format!("dimension must be 2 or 3, got {d}") })
        }
    }
}

/// A CSR entry's pair coupling `−μ n nᵀ` in copy `b`, which the solve (`cg.rs`) and its
/// preconditioner both read (twin: `coupling` in `shaders/cg.wgsl`): the robot at its other
/// end and the slot holding `μ` and `n`; `None` for a unary slot.
pub(super) fn coupling<'a, T: Real, const D: usize>(
    layout: &BatchLayout,
    slots: &'a [Slot<T, D>],
    b: usize,
    entry: u32,
) -> Option<(usize, &'a Slot<T, D>)> {
    if entry & ENTRY_UNARY != 0 {
        return None;
    }
    let leaf = &layout.pairs[entry as usize / 2];
    let other = if entry.is_multiple_of(2) { leaf.j } else { leaf.i } as usize;
    Some((other, &slots[b * layout.pairs.len() + entry as usize / 2]))
}

fn no_metrics<T: Real>() -> CopyMetrics<T> {
    CopyMetrics {
        min_distance: T::of(f64::INFINITY),
        edge_max: -T::one(),
        edge_sum: T::zero(),
        edge_final: -T::one(),
        observations: 0,
        first_collision: None,
        goals_reached: None,
    }
}

impl<T: Real, const D: usize> CpuBatch<T, D> {
    /// The pipeline's buffers for `layout` (whose dimension must be `D`), at its states.
    pub fn new(layout: BatchLayout) -> Result<Self> {
        if layout.dim != D {
            return Err(Error::Dimension { what: "CPU batch".into(), expected: D, got: layout.dim });
        }
        let (n, b, u) = (layout.robots, layout.batch, layout.unaries.len());
        let vectors = |flat: &[f64]| -> Vec<SVector<T, D>> {
            flat.chunks_exact(D).map(|c| SVector::from_fn(|k, _| T::of(c[k]))).collect()
        };
        let cycle_goals: Vec<usize> =
            (0..u).filter(|&k| matches!(layout.unaries[k].goal, GoalPath::Cycle { .. })).collect();
        let mut groups: Vec<Vec<usize>> = Vec::new();
        for &k in &cycle_goals {
            if let GoalPath::Cycle { group, .. } = layout.unaries[k].goal {
                if group != super::layout::NO_GROUP {
                    groups.resize(groups.len().max(group as usize + 1), Vec::new());
                    groups[group as usize].push(k);
                }
            }
        }
        Ok(Self {
            run: RunParams::at(&layout, crate::Framework::Decentralized, 0.0),
            knots: layout.bump_knots.iter().map(|&k| T::of(k)).collect(),
            cycle_goals,
            groups,
            x: vectors(&layout.positions),
            sensed: Vec::new(),
            noise: (Vec::new(), None),
            v: vectors(&layout.velocities),
            a: vec![SVector::zeros(); b * n],
            slots: vec![Slot::default(); b * layout.pairs.len()],
            pair_tables: match layout.copy_leaves.is_empty() {
                true => vec![pair_table::PairTable::new(&layout.pairs)],
                false => (0..b).map(|c| pair_table::PairTable::new(layout.pairs_of(c))).collect(),
            },
            unary_tables: match layout.copy_leaves.is_empty() {
                true => vec![unary_table::UnaryTable::new(&layout.unaries)],
                false => (0..b).map(|c| unary_table::UnaryTable::new(layout.unaries_of(c))).collect(),
            },
            pair_energy: vec![T::zero(); b * evaluate::chunks(layout.pairs.len())],
            robot_energy: vec![T::zero(); b * n],
            rmps: vec![RobotRmp { f: SVector::zeros(), m: SMatrix::zeros() }; b * n],
            singular: vec![false; b * n],
            start: vec![[SVector::zeros(); 2]; b * n],
            sums: vec![[SVector::zeros(); 2]; b * n],
            limited: vec![false; b * n],
            headings: (0..b).flat_map(|_| layout.start_headings()).map(|d| d.map(T::of)).collect(),
            turns: match layout.kinds.iter().any(|k| k.look_ahead().is_some()) {
                true => vec![[T::zero(); 4]; b * n],
                false => Vec::new(),
            },
            cycle_current: layout.cycle_current.clone(),
            arrived: vec![false; b * u],
            advances: vec![0; b * u],
            clock: Clock::default(),
            metrics: vec![no_metrics(); b],
            collided: vec![false; b * layout.leaves_per_copy()],
            previous: vec![SVector::zeros(); b * n],
            jerk: vec![T::zero(); b * n],
            monitors: vec![Monitor::default(); b],
            cg: vec![CgWorst::default(); b],
            work: cg::Work::new(&layout),
            neighbourhood: layout.neighbours.as_ref().map(|nc| {
                let pair = layout.neighbour_pair(0, 0).expect("the layout has a neighbour collision");
                neighbours::Neighbourhood::new(pair, nc.cutoff(), nc.reach(), b, n)
            }),
            vector: vector_path(),
            layout,
        })
    }

    /// Runs one pass.
    pub fn run_pass(&mut self, pass: Pass) {
        match pass {
            Pass::Evaluate => self.evaluate(),
            Pass::Reduce => self.reduce(),
            Pass::Resolve => self.resolve(),
            Pass::CgSolve => self.cg_solve(),
            Pass::Euler => self.euler(),
            Pass::Rk4Begin => self.rk4_begin(),
            Pass::Rk4K1 => self.rk4_stage(T::one(), 0.5),
            Pass::Rk4K2 | Pass::Rk4K3 => self.rk4_stage(T::of(2.0), if pass == Pass::Rk4K2 { 0.5 } else { 1.0 }),
            Pass::Rk4Finish => self.rk4_finish(),
            Pass::GoalsArrived => self.goals_arrived(),
            Pass::GoalsAdvance => self.goals_advance(),
            Pass::Observe => self.observe(),
            Pass::ObserveJerk => self.observe_jerk(),
            Pass::Monitor => self.monitor(),
        }
    }

    /// Whether the pair leaves take the vector path where they can: asked for, and in `f64`,
    /// the lanes' scalar.
    fn vector_path(&self) -> bool {
        self.vector && T::PRECISION == crate::real::Precision::F64
    }

    /// Whether this evaluation records the leaves' energies: the monitor on, at a step's start.
    fn recording(&self) -> bool {
        self.run.monitor && self.clock.fraction == 0.0
    }

    fn flat(&self, vectors: &[SVector<T, D>]) -> Vec<f64> {
        vectors.iter().flat_map(|v| v.iter().map(|c| c.to_f64())).collect()
    }
}

impl<T: Real, const D: usize> BatchBackend for CpuBatch<T, D> {
    fn backend(&self) -> Backend {
        Backend::Cpu
    }

    fn describe(&self) -> String {
        let scalar = match T::PRECISION {
            crate::real::Precision::F32 => "float32",
            crate::real::Precision::F64 => "float64",
        };
        format!("CPU pipeline ({scalar}, {} threads)", rayon::current_num_threads())
    }

    fn layout(&self) -> &BatchLayout {
        &self.layout
    }

    fn configure(&mut self, run: &RunParams) -> Result<()> {
        self.run = *run;
        self.cg.iter_mut().for_each(|w| *w = CgWorst::default());
        Ok(())
    }

    fn run_passes(&mut self, passes: &[Pass]) -> Result<()> {
        // On a worker thread of the pool, a parallel loop of one chunk runs in place: small teams
        // pay no hand-off per pass.
        rayon::scope(|_| passes.iter().for_each(|&p| self.run_pass(p)));
        Ok(())
    }

    fn step(&mut self, steps: usize) -> Result<()> {
        let passes = Pass::step(self.run.integrator, self.run.framework, self.run.monitor);
        rayon::scope(|_| (0..steps).for_each(|_| passes.iter().for_each(|&p| self.run_pass(p))));
        Ok(())
    }

    fn states(&mut self) -> Result<(Vec<f64>, Vec<f64>)> {
        Ok((self.flat(&self.x), self.flat(&self.v)))
    }

    fn headings(&mut self) -> Result<Vec<[f64; 3]>> {
        Ok(self.headings.iter().map(|d| d.map(T::to_f64)).collect())
    }

    fn set_states(&mut self, x: &[f64], v: &[f64]) -> Result<()> {
        let copy = |to: &mut [SVector<T, D>], from: &[f64]| {
            to.iter_mut().zip(from.chunks_exact(D)).for_each(|(t, f)| *t = SVector::from_fn(|k, _| T::of(f[k])))
        };
        copy(&mut self.x, x);
        copy(&mut self.v, v);
        Ok(())
    }

    fn accelerations(&mut self) -> Result<Vec<f64>> {
        Ok(self.flat(&self.a))
    }

    fn singular(&mut self) -> Result<Vec<bool>> {
        Ok(self.singular.clone())
    }

    fn cg(&mut self) -> Result<Vec<CgReport>> {
        Ok(self
            .cg
            .iter()
            .map(|w| {
                let s = w.solve.unwrap_or_default();
                CgReport::new(
                    w.rounds,
                    s.converged || w.solve.is_none(),
                    s.residual,
                    s.condition.to_f64(),
                    s.robot,
                    self.layout.evaluation_epsilon(T::default_epsilon().to_f64()),
                )
            })
            .collect())
    }

    fn lists_fit(&mut self) -> Result<()> {
        Ok(())
    }

    fn tallies(&mut self) -> Result<Tallies> {
        let watches = self.neighbourhood.as_ref().map(|nb| &nb.watch);
        let watch = |b: usize| watches.map(|w| &w[b]);
        Ok(Tallies {
            copies: (self.metrics.iter().zip(&self.monitors).enumerate())
                .map(|(b, (m, monitor))| CopyTally {
                    min_distance: m.min_distance.to_f64(),
                    edge_max: m.edge_max.to_f64(),
                    edge_sum: m.edge_sum.to_f64(),
                    edge_final: m.edge_final.to_f64(),
                    observations: m.observations,
                    neighbours_most: watch(b).map_or(0, |w| w.most),
                    neighbours_total: watch(b).map_or(0.0, |w| w.total as f64),
                    first_collision: m.first_collision,
                    goals_reached: m.goals_reached,
                    lyapunov_initial: monitor.initial.map(Real::to_f64),
                    lyapunov_max_increase: monitor.max_increase.map(Real::to_f64),
                })
                .collect(),
            collided: self.collided.clone(),
            neighbour_collisions: watches
                .map_or(Vec::new(), |w| w.iter().map(|w| w.collided.iter().copied().collect()).collect()),
            neighbours: self.neighbourhood.is_some(),
            jerk: self.jerk.iter().map(|j| j.to_f64()).collect(),
            limited: self.limited.clone(),
            advances: self.advances.clone(),
            cycles: self.cycle_current.clone(),
        })
    }

    fn clock(&mut self) -> Result<Clock> {
        Ok(self.clock)
    }

    fn precision(&self) -> crate::real::Precision {
        T::PRECISION
    }

    fn memory_bytes(&self) -> usize {
        fn bytes<X>(v: &[X]) -> usize {
            std::mem::size_of_val(v)
        }
        let l = &self.layout;
        let pair_tables: usize = self.pair_tables.iter().map(|t| t.bytes()).sum();
        let unary_tables: usize = self.unary_tables.iter().map(|t| t.bytes()).sum();
        let tables = bytes(&l.pairs)
            + pair_tables
            + unary_tables
            + bytes(&l.unaries)
            + bytes(&l.offsets)
            + bytes(&l.entries)
            + bytes(&self.knots);
        let states = bytes(&self.x) + bytes(&self.v) + bytes(&self.a) + bytes(&self.start) + bytes(&self.sums);
        let stages = bytes(&self.slots)
            + bytes(&self.pair_energy)
            + bytes(&self.robot_energy)
            + bytes(&self.rmps)
            + bytes(&self.previous)
            + bytes(&self.jerk);
        let flags = bytes(&self.singular) + bytes(&self.limited) + bytes(&self.collided);
        let neighbours = self.neighbourhood.as_ref().map_or(0, |nb| nb.bytes());
        tables + states + stages + flags + self.work.bytes() + neighbours
    }
}

/// The upper triangle of a 3×3 block in the flat RMP's order `xx, xy, xz, yy, yz, zz`.
const UPPER: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];

/// `Σ f(k)` over `0..len` in chunks of [`CHUNK`], each chunk summed in order into `partial`
/// (at least `len / CHUNK` rounded up long) and the chunks' sums added in order: the same bits
/// whatever the thread count.
pub(crate) fn par_sum<T: Real, F: Fn(usize) -> T + Sync>(partial: &mut [T], len: usize, f: F) -> T {
    let chunks = len.div_ceil(CHUNK);
    partial[..chunks].par_iter_mut().enumerate().for_each(|(c, p)| {
        *p = (c * CHUNK..((c + 1) * CHUNK).min(len)).fold(T::zero(), |s, k| s + f(k));
    });
    chunk_total(&partial[..chunks])
}

/// The chunks' sums of a [`par_sum`] (or of a pass that sums its chunks as it does) added in
/// order.
pub(crate) fn chunk_total<T: Real>(sums: &[T]) -> T {
    sums.iter().fold(T::zero(), |s, p| s + *p)
}

impl<T: Real, const D: usize> StageBuffers for CpuBatch<T, D> {
    fn slots(&mut self) -> Result<Vec<f64>> {
        let mut out = vec![0.0; self.slots.len() * SLOT];
        for (s, o) in self.slots.iter().zip(out.chunks_exact_mut(SLOT)) {
            for c in 0..D {
                (o[c], o[3 + c], o[9 + c]) = (s.f[0][c].to_f64(), s.f[1][c].to_f64(), s.n[c].to_f64());
            }
            (o[6], o[7], o[8]) = (s.mu[0].to_f64(), s.mu[1].to_f64(), s.lambda.to_f64());
        }
        Ok(out)
    }

    fn set_slots(&mut self, flat: &[f64]) -> Result<()> {
        for (s, o) in self.slots.iter_mut().zip(flat.chunks_exact(SLOT)) {
            for c in 0..D {
                (s.f[0][c], s.f[1][c], s.n[c]) = (T::of(o[c]), T::of(o[3 + c]), T::of(o[9 + c]));
            }
            (s.mu, s.lambda) = ([T::of(o[6]), T::of(o[7])], T::of(o[8]));
        }
        Ok(())
    }

    fn rmps(&mut self) -> Result<Vec<f64>> {
        let mut out = vec![0.0; self.rmps.len() * ROBOT_RMP];
        for (r, o) in self.rmps.iter().zip(out.chunks_exact_mut(ROBOT_RMP)) {
            o.iter_mut().zip(r.f.iter()).for_each(|(o, f)| *o = f.to_f64());
            for (k, (i, j)) in UPPER.iter().enumerate() {
                if *i < D && *j < D {
                    o[3 + k] = r.m[(*i, *j)].to_f64();
                }
            }
        }
        Ok(out)
    }

    fn set_rmps(&mut self, flat: &[f64]) -> Result<()> {
        for (r, o) in self.rmps.iter_mut().zip(flat.chunks_exact(ROBOT_RMP)) {
            r.f = SVector::from_fn(|c, _| T::of(o[c]));
            for (k, (i, j)) in UPPER.iter().enumerate() {
                if *i < D && *j < D {
                    (r.m[(*i, *j)], r.m[(*j, *i)]) = (T::of(o[3 + k]), T::of(o[3 + k]));
                }
            }
        }
        Ok(())
    }
}
