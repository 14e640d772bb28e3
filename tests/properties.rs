//! Properties over random inputs: any finite state of a random valid team gives finite
//! accelerations or a typed error, on every backend (never a panic, an inf or a NaN).

mod common;

use common::{random_team, Rng};
use proptest::prelude::*;
use swarm_rmp::batch;
use swarm_rmp::sim::Backend;
use swarm_rmp::{Error, Framework};

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn finite_states_give_finite_accelerations_or_a_typed_error(
        seed in 0u64..1_000_000,
        d in 2usize..=3,
        robots in 2usize..10,
        // Positions and velocities spread over 1 mm (robots on top of each other, inside every
        // safety distance) to 1 km.
        log_spread in -3.0f64..3.0,
        centralized in any::<bool>(),
    ) {
        let mut rng = Rng::new(seed);
        let (team, _, _) = random_team(&mut rng, d, robots, true);
        let spread = 10f64.powf(log_spread);
        let q = rng.vector(d * robots, -spread, spread);
        let qd = rng.vector(d * robots, -spread, spread);
        let framework = if centralized { Framework::Centralized } else { Framework::Decentralized };
        for backend in [Backend::Reference, Backend::Cpu, Backend::Gpu] {
            let result = match backend {
                Backend::Reference => team.resolve(framework, &q, &qd, 0.3),
                batched => batch::accelerations_on(batched, &team, framework, &q, &qd, 0.3),
            };
            match result {
                Ok(a) => prop_assert!(a.iter().all(|v| v.is_finite()), "{backend}, {framework}: {a}"),
                // The typed failures a state may cause; anything else (an I/O or GPU error) is a bug.
                Err(
                    Error::SingularMetric { .. }
                    | Error::NonFinite { .. }
                    | Error::IllConditioned { .. }
                    | Error::Invalid { .. },
                ) => {}
                Err(e) => prop_assert!(false, "{backend}, {framework}: unexpected error {e}"),
            }
        }
    }
}
