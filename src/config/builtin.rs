//! The built-in scenarios, kept as TOML files in `scenarios/` (they are executable docs:
//! each is parsed and stepped in a test).

/// (name, one-line description, TOML text).
pub const BUILTINS: &[(&str, &str, &str)] = &[
    (
        "demo",
        "default: the paper's dm = 3d filtration made small (d/4, one pore, 8 µs, the near-contact laws; ~2 min)",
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
    (
        "paper-dm2.5",
        "the paper's filtration, pores 2.5d, 5 % feed, d/9, 15 µs (hours)",
        include_str!("../../scenarios/paper-dm2.5.toml"),
    ),
    (
        "paper-dm3",
        "the paper's filtration, pores 3d, 5 % feed, d/9, 15 µs (hours)",
        include_str!("../../scenarios/paper-dm3.toml"),
    ),
    (
        "paper-dm3.6",
        "the paper's filtration, pores 3.6d, 5 % feed, d/9, 15 µs (hours)",
        include_str!("../../scenarios/paper-dm3.6.toml"),
    ),
    (
        "paper-backwash",
        "the paper's backwash sequence on 3d pores: 30 µs, 1 µs at −8×, 30 µs (many hours)",
        include_str!("../../scenarios/paper-backwash.toml"),
    ),
];

/// The TOML text of a built-in scenario.
pub fn get(name: &str) -> Option<&'static str> {
    BUILTINS
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, _, text)| *text)
}
