//! How accurate is each batched backend's centralized solve on crowded random teams (issue 8's
//! draw: formations of five, collision avoidance between all pairs, speeds up to 0.6 m/s)? For
//! three teams of each size, the relative error `|a − a_ref| / |a_ref|` against the
//! reference's direct solve, beside the error bound the backend reports (SPEC §4.2), or the
//! error it refused with.
//!
//! Run with `cargo run --release --example centralized_accuracy`.

#[path = "../tests/common/mod.rs"]
mod common;

use swarm_rmp::batch;
use swarm_rmp::sim::Backend;
use swarm_rmp::Framework;

fn main() -> swarm_rmp::Result<()> {
    println!("| robots | backend | error | bound | κ̂ | rounds |");
    println!("| --- | --- | --- | --- | --- | --- |");
    let mut rng = common::Rng::new(8);
    for n in [10, 20, 40, 80, 150] {
        for _ in 0..3 {
            let (team, q, qd) = common::realistic_team(&mut rng, n);
            let reference = team.resolve(Framework::Centralized, &q, &qd, 0.0)?;
            for backend in [Backend::Cpu, Backend::Gpu] {
                match batch::solve_on(backend, &team, Framework::Centralized, &q, &qd, 0.0) {
                    Ok((a, quality)) => println!(
                        "| {n} | {backend} | {:.1e} | {:.1e} | {:.1e} | {} |",
                        (&a - &reference).norm() / reference.norm(),
                        quality.error_bound,
                        quality.condition,
                        quality.rounds
                    ),
                    Err(e) => println!("| {n} | {backend} | refused: {e} | | | |"),
                }
            }
        }
    }
    Ok(())
}
