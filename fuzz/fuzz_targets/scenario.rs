//! The scenario parser and builder on arbitrary text: an error or a scenario, never a panic
//! or a hang; a scenario's run settings are checked too.
#![no_main]

use libfuzzer_sys::fuzz_target;
use swarm_rmp::scenario::RunOptions;
use swarm_rmp::Scenario;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(scenario) = Scenario::parse(&text, "fuzz.toml", "fuzz") {
        let _ = scenario.sim_config(&RunOptions::default());
        let _ = scenario.metric_spec();
    }
});
