//! The GPU's neighbour search (`shaders/neighbours.wgsl`) against brute force, as the CPU's is
//! in `tests/neighbours.rs`: random swarms in 2-D and 3-D, one crowded cell, lattices on cell
//! edges, robots far outside, clusters with empty cells between them, several batch copies,
//! in f32 and f64; a robot past the lists' capacity is an error naming it. Needs an adapter
//! (CI installs lavapipe).

mod common;

use common::Rng;
use nalgebra::SVector;
use swarm_rmp::batch::gpu::GpuSearch;
use swarm_rmp::gpu::Gpu;
use swarm_rmp::neighbours::brute_force;

fn gpu() -> Gpu {
    Gpu::new().unwrap_or_else(|e| panic!("the GPU tests need an adapter: {e}"))
}

/// `copies` as the pipeline's `[d][B][N]` positions in `T`.
fn soa<T: swarm_rmp::batch::gpu::GpuReal, const D: usize>(copies: &[Vec<SVector<f64, D>>]) -> Vec<T> {
    let (b, n) = (copies.len(), copies[0].len());
    let mut out = vec![T::zero(); D * b * n];
    for (k, copy) in copies.iter().enumerate() {
        for (i, x) in copy.iter().enumerate() {
            for c in 0..D {
                out[(c * b + k) * n + i] = T::of(x[c]);
            }
        }
    }
    out
}

fn check<T: swarm_rmp::batch::gpu::GpuReal, const D: usize>(
    gpu: &Gpu,
    name: &str,
    copies: &[Vec<SVector<f64, D>>],
    cutoff: f64,
) {
    let n = copies[0].len();
    let search = GpuSearch::new::<T>(gpu, D, n, copies.len(), cutoff, n * (n - 1)).unwrap();
    let lists = search.run::<T>(gpu, &soa::<T, D>(copies)).unwrap();
    for (b, copy) in copies.iter().enumerate() {
        let x: Vec<SVector<T, D>> = copy.iter().map(|v| v.map(T::of)).collect();
        assert_eq!(lists[b], brute_force(&x, cutoff), "{name}: copy {b}");
    }
}

fn random<const D: usize>(rng: &mut Rng, n: usize, side: f64) -> Vec<SVector<f64, D>> {
    (0..n).map(|_| SVector::from_fn(|_, _| rng.range(-side / 2.0, side / 2.0))).collect()
}

fn both<const D: usize>(gpu: &Gpu, name: &str, copies: &[Vec<SVector<f64, D>>], cutoff: f64) {
    check::<f32, D>(gpu, name, copies, cutoff);
    if gpu.f64 {
        check::<f64, D>(gpu, name, copies, cutoff);
    }
}

#[test]
fn the_gpu_search_matches_brute_force() {
    let gpu = gpu();
    let mut rng = Rng::new(95);
    for (n, side, cutoff) in [(700, 10.0, 1.0), (500, 3.0, 0.5), (300, 50.0, 2.0)] {
        let copies2: Vec<_> = (0..3).map(|_| random::<2>(&mut rng, n, side)).collect();
        both(&gpu, &format!("2-D n {n}"), &copies2, cutoff);
        let copies3: Vec<_> = (0..2).map(|_| random::<3>(&mut rng, n, side)).collect();
        both(&gpu, &format!("3-D n {n}"), &copies3, cutoff);
    }
    // One crowded cell, lattices exactly on cell edges, far robots, clusters with gaps.
    both(&gpu, "one cell", &[random::<2>(&mut rng, 200, 0.05)], 1.0);
    for spacing in [1.0, 0.5, 0.25] {
        let lattice: Vec<SVector<f64, 2>> =
            (0..400).map(|k| SVector::from([(k % 20) as f64 * spacing, (k / 20) as f64 * spacing])).collect();
        both(&gpu, &format!("lattice {spacing}"), &[lattice], 1.0);
    }
    let mut far = random::<2>(&mut rng, 100, 5.0);
    far.extend([[1e9, 1e9], [1e9 + 0.5, 1e9], [-1e12, 3.0], [-7.3, -1e15]].map(SVector::from));
    both(&gpu, "far outside", &[far], 1.0);
    let mut clusters: Vec<SVector<f64, 3>> = Vec::new();
    for c in 0..6 {
        clusters.extend(random::<3>(&mut rng, 30, 1.5).into_iter().map(|v| v.add_scalar(c as f64 * 7.5)));
    }
    clusters.extend([SVector::from([0.1, 0.1, 0.1]); 3]);
    both(&gpu, "clusters", &[clusters], 1.0);
}

#[test]
fn lists_past_their_room_are_an_error_naming_the_robot() {
    // 50 robots 5 m apart (no pairs), then 12 in one spot (11 neighbours each): with room for
    // 64 entries, robot 50 + k's list starts at 11 k, so robot 55's is the first that does not
    // fit (55 to 65 past 64), among 132 entries in all.
    let gpu = gpu();
    let mut x: Vec<SVector<f64, 2>> =
        (0..50).map(|k| SVector::from([5.0 * (k % 10) as f64, 5.0 * (k / 10) as f64])).collect();
    x.extend([SVector::from([100.0, 100.0]); 12]);
    let search = GpuSearch::new::<f32>(&gpu, 2, x.len(), 1, 1.0, 64).unwrap();
    let e = search.run::<f32>(&gpu, &soa::<f32, 2>(&[x])).unwrap_err().to_string();
    assert!(e.contains("batch copy 0 ran out of room at robot 55") && e.contains("132 pairs"), "{e}");
    assert!(e.contains("room for 64"), "{e}");
}
