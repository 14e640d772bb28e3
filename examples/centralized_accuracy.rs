//! How accurate is each batched backend's centralized solve on crowded random teams (issue 8's
//! draw: formations of five, collision avoidance between all pairs, speeds up to 0.6 m/s)? For
//! three teams of each size and each backend and precision, the relative error
//! `|a − a_ref| / |a_ref|` against the reference's direct solve and the worst per robot
//! `|a_i − a_ref,i| / (1 + |a_ref,i|)`, beside the error bound the backend reports (SPEC
//! §4.2), or the error it refused with.
//!
//! Run with `cargo run --release --example centralized_accuracy`.

#[path = "../tests/common/mod.rs"]
mod common;

use nalgebra::DVector;
use swarm_rmp::batch::{self, Precision};
use swarm_rmp::sim::Backend;
use swarm_rmp::Framework;

/// The worst per-robot `|a_i − a_ref,i| / (1 + |a_ref,i|)` of `d`-vectors.
fn per_robot(a: &DVector<f64>, reference: &DVector<f64>, d: usize) -> f64 {
    (0..a.len() / d)
        .map(|r| (a.rows(r * d, d) - reference.rows(r * d, d)).norm() / (1.0 + reference.rows(r * d, d).norm()))
        .fold(0.0, f64::max)
}

fn main() -> swarm_rmp::Result<()> {
    println!("| robots | backend | error | per robot | bound | κ̂ | rounds |");
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    let mut rng = common::Rng::new(8);
    for n in [10, 20, 40, 80, 150] {
        for _ in 0..3 {
            let (team, q, qd) = common::realistic_team(&mut rng, n);
            let reference = team.resolve(Framework::Centralized, &q, &qd, 0.0)?;
            let runs = [(Backend::Cpu, Precision::F64), (Backend::Gpu, Precision::F32), (Backend::Gpu, Precision::F64)];
            for (backend, precision) in runs {
                match batch::solve_on(backend, Some(precision), &team, Framework::Centralized, &q, &qd, 0.0) {
                    Ok((a, quality)) => println!(
                        "| {n} | {backend} {precision} | {:.1e} | {:.1e} | {:.1e} | {:.1e} | {} |",
                        (&a - &reference).norm() / reference.norm(),
                        per_robot(&a, &reference, team.dim()),
                        quality.error_bound,
                        quality.condition,
                        quality.rounds
                    ),
                    Err(e) => println!("| {n} | {backend} {precision} | refused: {e} | | | | |"),
                }
            }
        }
    }
    Ok(())
}
