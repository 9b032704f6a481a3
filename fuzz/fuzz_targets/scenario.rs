//! Scenario XML: a scenario whose agents, once placed, step to finite positions, or an error.
#![no_main]

use std::path::Path;

use crowd::asset::scenario;
use crowd::sim::scenario::Simulation;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(file) = scenario::parse(text, Path::new("fuzz.scenario.xml")) else {
        return;
    };
    // A few agents per group, so that a case stays quick whatever counts the file asks for.
    let small = file.scenario.with_agents(file.scenario.groups.len().max(8));
    if let Ok(mut sim) = Simulation::new(&small, 1) {
        for _ in 0..3 {
            sim.step();
        }
        assert!(sim.positions.iter().all(|p| p.is_finite()));
    }
});
