//! The built-in scenarios, kept as TOML files in `scenarios/` (they are executable docs:
//! each is parsed and stepped in a test).

/// (name, one-line description, TOML text).
pub const BUILTINS: &[(&str, &str, &str)] = &[
    (
        "demo",
        "default: clean dm = 3d membrane at d/4, 0.3 µs (about a minute)",
        include_str!("../../scenarios/demo.toml"),
    ),
    (
        "clean-dm2.5",
        "clean membrane, pores 2.5d (250 nm), paper grid d/9, 1 µs",
        include_str!("../../scenarios/clean-dm2.5.toml"),
    ),
    (
        "clean-dm3",
        "clean membrane, pores 3d (300 nm), paper grid d/9, 1 µs",
        include_str!("../../scenarios/clean-dm3.toml"),
    ),
    (
        "clean-dm3.6",
        "clean membrane, pores 3.6d (360 nm), paper grid d/9, 1 µs",
        include_str!("../../scenarios/clean-dm3.6.toml"),
    ),
];

/// The TOML text of a built-in scenario.
pub fn get(name: &str) -> Option<&'static str> {
    BUILTINS
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, _, text)| *text)
}
