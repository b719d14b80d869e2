//! Which build of foulsim made a run. `scenario.toml` opens with one comment line per
//! process that stepped the run ("started by …", "resumed at t = … by …"), and
//! `summary.json` lists them as `made_by`. A resume by another build is noted: a stopped
//! and resumed run repeats an unbroken one bit for bit only within one build.

/// This build: the crate's version and the commit it was made from (see build.rs).
pub const BUILD: &str = concat!(
    "foulsim ",
    env!("CARGO_PKG_VERSION"),
    " (",
    env!("FOULSIM_COMMIT"),
    ")"
);

/// The prefix of a stamp line in `scenario.toml` (a TOML comment).
const MARK: &str = "# made: ";

/// The stamp of a fresh run.
pub fn started() -> String {
    format!("started by {BUILD}")
}

/// The stamp of a resume from a checkpoint at time `t`, s.
pub fn resumed(t: f64) -> String {
    format!("resumed at t = {:.4} µs by {BUILD}", t * 1e6)
}

/// The stamps at the head of a `scenario.toml`'s text, oldest first (none in a file
/// written before stamps were).
pub fn stamps(text: &str) -> Vec<String> {
    text.lines()
        .map_while(|l| l.strip_prefix(MARK))
        .map(str::to_string)
        .collect()
}

/// A `scenario.toml`'s text: its stamps, then the scenario.
pub fn stamped(stamps: &[String], toml: &str) -> String {
    let mut text: String = stamps.iter().map(|s| format!("{MARK}{s}\n")).collect();
    text.push_str(toml);
    text
}

/// The build a stamp names (what follows its last " by ").
pub fn build_of(stamp: &str) -> &str {
    stamp.rsplit(" by ").next().unwrap_or(stamp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_round_trip_and_leave_the_scenario_as_it_was() {
        let toml = "name = \"demo\"\n\n[domain]\nlength = [1.0, 2.0, 3.0]\n";
        let made = [started(), resumed(6e-6)];
        let text = stamped(&made, toml);
        assert_eq!(stamps(&text), made);
        assert!(text.ends_with(toml));
        assert_eq!(build_of(&made[0]), BUILD);
        assert_eq!(build_of(&made[1]), BUILD);
        assert!(made[1].starts_with("resumed at t = 6.0000 µs by foulsim "));
        // A file without stamps, and the TOML parser, see the scenario alone.
        assert!(stamps(toml).is_empty());
        let parsed: toml::Table = text.parse().unwrap();
        assert_eq!(parsed["name"].as_str(), Some("demo"));
    }
}
