//! Which build of foulsim made a run. `scenario.toml` opens with one comment line per
//! process that stepped the run ("started by …", "resumed at t = … by …"), and
//! `summary.json` lists them as `made_by`. A resume by a build of other code, or by
//! another compiler or profile, is noted: a stopped and resumed run repeats an unbroken one
//! bit for bit only within one build's code and compiler.

/// This build: the crate's version; the commit it was made from ("+changes <hash>" where
/// the code was edited), with the last commit that changed the code where that is an
/// earlier one; the compiler, profile and target (see build.rs). For example "foulsim 0.1.0
/// (604bbd1ae2a4; code from 08b9dfa2b460; rustc 1.95.0 59807616e, release, opt-level 3,
/// x86_64-unknown-linux-gnu)".
pub const BUILD: &str = concat!(
    "foulsim ",
    env!("CARGO_PKG_VERSION"),
    " (",
    env!("FOULSIM_STAMP"),
    ")"
);

/// The prefix of a stamp line in `scenario.toml` (a TOML comment).
const MARK: &str = "# made: ";

/// The stamp of a fresh run.
pub fn started() -> String {
    format!("started by {BUILD}")
}

/// The stamps at the head of a `scenario.toml`'s text, oldest first (none in a file
/// written before stamps were).
pub fn stamps(text: &str) -> Vec<String> {
    text.lines()
        .map_while(|l| l.strip_prefix(MARK))
        .map(str::to_string)
        .collect()
}

/// The stamps of the run in `dir` (its `scenario.toml`'s), for a file computed from the
/// run (`compare.json`, `deposit_resistance.json`); none where the file is missing.
pub fn stamps_of_run(dir: &std::path::Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("scenario.toml"))
        .map(|t| stamps(&t))
        .unwrap_or_default()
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

/// The parts of a build's stamp within its parentheses: "c; code from k; rustc …".
fn parts_of(build: &str) -> impl Iterator<Item = &str> {
    build
        .split_once(" (")
        .map_or(build, |(_, r)| r.strip_suffix(')').unwrap_or(r))
        .split("; ")
}

/// The code a build was made from: the commit that last changed it ("… (c; code from k)"
/// names k, "… (c)" c), so that builds apart only outside the code (docs, tests) are one.
/// An edited build's is "+changes <hash>" whatever commit it was edited from: the hash is
/// of every code file's path and content, so it names the code by itself.
pub fn code_of(build: &str) -> &str {
    let mut parts = parts_of(build);
    let first = parts.next().unwrap_or(build);
    if let Some(i) = first.find("+changes ") {
        return &first[i..];
    }
    parts
        .find_map(|p| p.strip_prefix("code from "))
        .unwrap_or(first)
}

/// The compiler, profile and target a build names ("rustc 1.95.0 59807616e, release,
/// opt-level 3, x86_64-unknown-linux-gnu"); `None` for a build stamped before stamps named
/// them.
pub fn compiler_of(build: &str) -> Option<&str> {
    parts_of(build).find(|p| p.starts_with("rustc "))
}

/// Whether a build cannot be told from its stamp: made outside git, edited by a build
/// that stamped no hash of the edits, or by a compiler that could not say what it is.
pub fn untold(build: &str) -> bool {
    let code = code_of(build);
    code == "unknown"
        || code.ends_with("+changes")
        || compiler_of(build).is_some_and(|c| c.starts_with("rustc unknown"))
}

/// The time of a resume's stamp, µs as written; `None` for another stamp.
fn resumed_at(stamp: &str) -> Option<f64> {
    stamp
        .strip_prefix("resumed at t = ")?
        .split(" µs")
        .next()?
        .parse()
        .ok()
}

/// The stamps of a run resumed by `build` from its checkpoint at `t` (s), and a note for
/// the user. A resume stamped at or after the checkpoint's time is dropped first: its
/// steps are cut back and done again now, so the checkpoint's own writer is the last stamp
/// left. The note says when that writer is a build of other code or of another compiler or
/// profile, or when either cannot be told (made outside git, edited without a hash, or by
/// a compiler that did not say).
pub fn on_resume(stamps: Vec<String>, t: f64, build: &str) -> (Vec<String>, Option<String>) {
    on_continue(
        stamps,
        t,
        build,
        &format!("resumed at t = {:.4} µs", t * 1e6),
    )
}

/// As [`on_resume`], for a run that goes on from the checkpoint at `t` (s) in the way
/// `how` says ("resumed at t = … µs", "branched from … at t = … µs"), stamped last.
pub fn on_continue(
    mut stamps: Vec<String>,
    t: f64,
    build: &str,
    how: &str,
) -> (Vec<String>, Option<String>) {
    // Written to 1e-4 µs: a stamp within half of that of t is this checkpoint's time.
    let t_us = t * 1e6 - 0.5e-4;
    while stamps
        .last()
        .and_then(|s| resumed_at(s))
        .is_some_and(|at| at >= t_us)
    {
        stamps.pop();
    }
    let note = stamps.last().map(|s| build_of(s)).and_then(|by| {
        if code_of(by) != code_of(build) {
            Some(format!(
                "the run's checkpoint was written by {by}, and this is {build}: the \
                 continuation repeats an unbroken run bit for bit only within one build's code"
            ))
        } else if untold(by) || untold(build) {
            Some(format!(
                "the build that wrote the checkpoint ({by}) or this one ({build}) cannot be \
                 told by its stamp, so whether they are one cannot be either: the \
                 continuation repeats an unbroken run bit for bit only within one build's code \
                 and compiler"
            ))
        } else if compiler_of(by)
            .zip(compiler_of(build))
            .is_some_and(|(a, b)| a != b)
        {
            Some(format!(
                "the run's checkpoint was written by {by}, and this is {build}: the same \
                 code by another compiler or profile may round otherwise, and the \
                 continuation repeats an unbroken run bit for bit only within one build's \
                 code and compiler"
            ))
        } else {
            None
        }
    });
    stamps.push(format!("{how} by {build}"));
    (stamps, note)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The note of a resume by `resumer` at 1 µs of a run started by `writer`.
    fn note_after(writer: &str, resumer: &str) -> Option<String> {
        on_resume(vec![format!("started by {writer}")], 1e-6, resumer).1
    }

    #[test]
    fn stamps_round_trip_and_leave_the_scenario_as_it_was() {
        let toml = "name = \"demo\"\n\n[domain]\nlength = [1.0, 2.0, 3.0]\n";
        let (made, _) = on_resume(vec![started()], 6e-6, BUILD);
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

    /// A resume names the checkpoint's writer: a later resume whose steps are cut back
    /// (it stopped before its first checkpoint) is dropped from the stamps, not compared.
    #[test]
    fn a_resume_compares_with_the_build_that_wrote_the_checkpoint() {
        let (a, b) = ("foulsim 1 (a)", "foulsim 1 (b)");
        let start = format!("started by {a}");
        // b resumed at 6 µs and died before a checkpoint; a resumes from 6 µs again.
        let made = vec![start.clone(), format!("resumed at t = 6.0000 µs by {b}")];
        let (made, note) = on_resume(made, 6e-6, a);
        assert_eq!(
            made,
            [start.clone(), format!("resumed at t = 6.0000 µs by {a}")]
        );
        assert_eq!(note, None);
        // b resumes from a later checkpoint, written by a: noted.
        let (made, note) = on_resume(made, 7e-6, b);
        assert_eq!(made.len(), 3);
        assert!(note
            .unwrap()
            .contains(&format!("written by {a}, and this is {b}")));
        // A build apart by docs or tests alone has the same code: not noted; one whose
        // code is another's is, whichever way the stamps are written.
        let (docs, later) = ("foulsim 1 (d; code from a)", "foulsim 1 (e; code from d)");
        assert_eq!(code_of(docs), "a");
        assert_eq!(code_of(a), "a");
        assert_eq!(code_of("foulsim 1 (a+changes)"), "a+changes");
        assert_eq!(code_of("foulsim 1 (unknown)"), "unknown");
        let note = note_after(a, docs);
        assert_eq!(note, None);
        let note = note_after(docs, a);
        assert_eq!(note, None);
        let note = note_after(docs, later);
        assert!(note
            .unwrap()
            .contains(&format!("written by {docs}, and this is {later}")));
        // An edited build names a hash of its code's files: the same files are the same
        // code, other files other code. One stamped without a hash (before stamps had
        // one) or outside git cannot tell, even against its own stamp.
        let (e1, e2) = ("foulsim 1 (a+changes 111)", "foulsim 1 (a+changes 222)");
        assert_eq!(code_of(e1), "+changes 111");
        let note = note_after(e1, e1);
        assert_eq!(note, None);
        // The hash covers all the code's files, so the same files edited from a commit
        // apart only in docs are the same code.
        let note = note_after(e1, "foulsim 1 (d+changes 111)");
        assert_eq!(note, None);
        let note = note_after(e1, e2);
        assert!(note
            .unwrap()
            .contains(&format!("written by {e1}, and this is {e2}")));
        for untold in [
            "foulsim 1 (a+changes)",
            "foulsim 1 (unknown)",
            "foulsim 1 (a; rustc unknown, release, opt-level 3, t)",
        ] {
            let note = note_after(untold, untold);
            assert!(note.unwrap().contains("cannot be told"), "{untold}");
        }
    }

    /// The compiler and profile are read apart from the code: a build of the same code by
    /// another compiler is noted, and a stamp that names none (written before stamps did)
    /// is compared by its code alone.
    #[test]
    fn a_resume_by_another_compiler_is_noted() {
        let a = "foulsim 1 (d; code from a; rustc 1.95.0 59807616e, release)";
        let b = "foulsim 1 (a; rustc 1.96.0 0123456789, release)";
        let debug = "foulsim 1 (a; rustc 1.95.0 59807616e, debug)";
        assert_eq!(code_of(a), "a");
        assert_eq!(code_of(b), "a");
        assert_eq!(compiler_of(a), Some("rustc 1.95.0 59807616e, release"));
        assert_eq!(compiler_of("foulsim 1 (a; code from k)"), None);
        assert_eq!(
            code_of("foulsim 1 (a+changes 1f; rustc 1, release)"),
            "+changes 1f"
        );
        for other in [b, debug] {
            let note = note_after(a, other);
            assert!(
                note.unwrap().contains("another compiler or profile"),
                "{other}"
            );
        }
        let same = "foulsim 1 (e; code from a; rustc 1.95.0 59807616e, release)";
        let note = note_after(a, same);
        assert_eq!(note, None);
        let note = note_after("foulsim 1 (a)", a);
        assert_eq!(note, None);
        // This build names its compiler and profile.
        assert!(
            compiler_of(BUILD).is_some_and(|c| c.starts_with("rustc ")),
            "{BUILD}"
        );
    }
}
