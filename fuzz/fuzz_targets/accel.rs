//! `swarm-rmp accel` end to end on arbitrary scenario text: every accepted scenario resolves to
//! finite accelerations or a typed error on the reference and the CPU backend, in both
//! frameworks (the GPU is left out: opening a device per input is too slow for fuzzing).
#![no_main]

use libfuzzer_sys::fuzz_target;
use swarm_rmp::sim::Backend;
use swarm_rmp::{Framework, Scenario};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(scenario) = Scenario::parse(&text, "fuzz.toml", "fuzz") else { return };
    // Keep each input fast: the parser accepts `pairs = "all"` on any team.
    if scenario.robots() > 64 || scenario.team().is_some_and(|t| t.subtasks().len() > 4096) {
        return;
    }
    for framework in [Framework::Centralized, Framework::Decentralized] {
        for backend in [Backend::Reference, Backend::Cpu] {
            if let Ok(a) = scenario.initial_acceleration_on(framework, backend) {
                assert!(a.iter().all(|v| v.is_finite()), "{backend}, {framework}: {a}");
            }
        }
    }
});
