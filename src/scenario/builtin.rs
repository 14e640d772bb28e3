//! The paper's scenarios of SPEC §7, a mixed team of ground robots and drones and the formation on
//! the Robotarium's unicycles (issue 25),
//! compiled in from `scenarios/*.toml`.

/// `(name, TOML text)` of every built-in scenario.
pub const BUILTINS: &[(&str, &str)] = &[
    ("formation-rmpa", include_str!("../../scenarios/formation-rmpa.toml")),
    ("formation-rmpb", include_str!("../../scenarios/formation-rmpb.toml")),
    ("potential-equivalence", include_str!("../../scenarios/potential-equivalence.toml")),
    ("potential-equivalence-baseline", include_str!("../../scenarios/potential-equivalence-baseline.toml")),
    ("goal-swap-rmpa", include_str!("../../scenarios/goal-swap-rmpa.toml")),
    ("goal-swap-rmpb", include_str!("../../scenarios/goal-swap-rmpb.toml")),
    ("goal-swap-decentralized", include_str!("../../scenarios/goal-swap-decentralized.toml")),
    ("two-teams", include_str!("../../scenarios/two-teams.toml")),
    ("cyclic-pursuit", include_str!("../../scenarios/cyclic-pursuit.toml")),
    ("mixed-team-3d", include_str!("../../scenarios/mixed-team-3d.toml")),
    ("robotarium-formation", include_str!("../../scenarios/robotarium-formation.toml")),
];

/// The text of a built-in.
pub(super) fn text(name: &str) -> Option<&'static str> {
    BUILTINS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}
