//! `foulsim compare`: two groups of runs (say, three seeds of dm = 3d against three of
//! 2.5d) compared as the paper's Fig. 3 compares pore sizes. Each run's interval-mean
//! flux of one stage is smoothed (diagnostics::crossing::moving_mean), each group is
//! averaged on the range all its runs and the other group's cover, against the time and
//! the permeate volume per area since the stage began, and the crossings of the two means, and
//! of every pair of single runs, are listed. The paper's one 8d × 8d section averages four
//! pores that share a feed; the mean of one-pore runs with different seeds is its analogue
//! (docs/filtration.md).
//!
//! Writes, in the output directory: `compare_time.csv` and `compare_volume.csv` (the grid,
//! both means and every run's smoothed flux), `compare.json` (the crossings), and
//! `compare_flux_time.png`, `compare_flux_volume.png`.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use plotters::style::RGBColor;
use serde::Serialize;

use crate::diagnostics::crossing::{
    common_grid, crossings, interpolate, moving_mean, on_grid, pointwise_mean, Crossing,
};
use crate::output::plot::{line_plot, Series};
use crate::output::{provenance, timeseries};

/// One run's smoothed flux in one stage, against the time since the stage began and
/// against the permeate volume per area filtered since then.
#[derive(Debug, Clone)]
pub struct RunCurve {
    pub dir: PathBuf,
    /// (t since the stage's start in s, J in m/s) at the middle of each output interval.
    pub time: Vec<(f64, f64)>,
    /// (V in m, J in m/s) at the same points; `Err` says where V stops growing (a
    /// backwash, or a pore closed so far that the noise reverses the flux).
    pub volume: Result<Vec<(f64, f64)>, String>,
    /// The builds that made the run (its `scenario.toml`'s stamps; empty without one).
    pub made_by: Vec<String>,
}

/// What `compare` was asked.
#[derive(Debug, Clone)]
pub struct CompareOptions {
    /// The stage compared, by name (default: each run's first).
    pub stage: Option<String>,
    /// The smoothing window in s.
    pub window: f64,
    /// The two groups' names.
    pub labels: [String; 2],
}

/// The crossings of one comparison (against time or against volume).
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// The range every run covers.
    pub range: [f64; 2],
    /// Crossings of the two groups' means; "falls below" is A below B after it.
    pub means: Vec<Crossing>,
    /// Crossings of every single run of A with every one of B.
    pub pairs: Vec<PairCrossings>,
}

#[derive(Debug, Clone, Serialize)]
pub struct PairCrossings {
    pub a: String,
    pub b: String,
    pub crossings: Vec<Crossing>,
}

#[derive(Debug, Clone, Serialize)]
pub struct CompareSummary {
    /// The build that made this comparison.
    pub build: String,
    pub stage: Option<String>,
    pub window: f64,
    pub labels: [String; 2],
    pub runs: [Vec<String>; 2],
    /// Each run's builds, in the order of `runs` (as its `summary.json`'s `made_by`).
    pub runs_made_by: [Vec<Vec<String>>; 2],
    pub time: Comparison,
    /// `None` where a run's V does not grow in the stage, or the runs share no range.
    pub volume: Option<Comparison>,
    /// Why the volume was not compared.
    pub volume_not_compared: Option<String>,
}

/// Reads a run's `timeseries.csv` and smooths the stage's flux.
pub fn run_curve(dir: &Path, stage: Option<&str>, window: f64) -> anyhow::Result<RunCurve> {
    let path = dir.join("timeseries.csv");
    anyhow::ensure!(
        path.is_file(),
        "{}: no timeseries.csv (expected the output directory of a run)",
        dir.display()
    );
    let rows = timeseries::read(&path)?;
    let Some(first) = rows.first() else {
        bail!("{}: timeseries.csv has no rows yet", dir.display());
    };
    let name = stage.unwrap_or(&first.stage);
    let Some(start) = rows.iter().position(|r| r.stage == name) else {
        let mut names: Vec<&str> = rows.iter().map(|r| r.stage.as_str()).collect();
        names.dedup();
        bail!(
            "{}: no stage `{name}` (its stages: {})",
            dir.display(),
            names.join(", ")
        );
    };
    let n = rows[start..].iter().take_while(|r| r.stage == name).count();
    if rows[start + n..].iter().any(|r| r.stage == name) {
        bail!(
            "{}: more than one stage is named `{name}`; compare needs a stage name that appears once",
            dir.display()
        );
    }
    let stage_rows = &rows[start..start + n];
    if stage_rows.len() < 2 {
        bail!(
            "{}: stage `{name}` has {} row(s) in timeseries.csv; a flux curve needs 2 or more",
            dir.display(),
            stage_rows.len()
        );
    }
    let before = start.checked_sub(1).map(|k| &rows[k]);
    let time: Vec<(f64, f64)> = timeseries::interval_midpoints(before, stage_rows, |r| r.t)
        .into_iter()
        .zip(stage_rows)
        .map(|(t, r)| (t, r.flux_mean))
        .collect();
    let volume = timeseries::interval_midpoints(before, stage_rows, |r| r.volume);
    let time = moving_mean(&time, window);
    let volume = match volume.windows(2).position(|w| w[1] <= w[0]) {
        Some(k) => Err(format!(
            "{}: the permeate volume does not grow at t = {:.4} µs into stage `{name}`",
            dir.display(),
            time[k + 1].0 * 1e6
        )),
        None => Ok(volume
            .iter()
            .zip(&time)
            .map(|(&v, &(_, j))| (v, j))
            .collect()),
    };
    Ok(RunCurve {
        dir: dir.to_path_buf(),
        time,
        volume,
        made_by: provenance::stamps_of_run(dir),
    })
}

/// Compares group A with group B.
pub fn compare(
    a: &[RunCurve],
    b: &[RunCurve],
    opts: &CompareOptions,
) -> anyhow::Result<(CompareSummary, [Grids; 2])> {
    anyhow::ensure!(
        !a.is_empty() && !b.is_empty(),
        "each group needs at least one run"
    );
    anyhow::ensure!(
        opts.labels[0] != opts.labels[1],
        "--labels {} {}: expected two different names (they name the CSV columns)",
        opts.labels[0],
        opts.labels[1]
    );
    let names = |g: &[RunCurve]| {
        g.iter()
            .map(|r| r.dir.display().to_string())
            .collect::<Vec<_>>()
    };
    let time_a: Vec<_> = a.iter().map(|r| r.time.clone()).collect();
    let time_b: Vec<_> = b.iter().map(|r| r.time.clone()).collect();
    let (time, time_grids) = compare_curves(&time_a, &time_b, a, b)
        .context("the runs share no range of time in the stage")?;
    let volume_a: Result<Vec<_>, String> = a.iter().map(|r| r.volume.clone()).collect();
    let volume_b: Result<Vec<_>, String> = b.iter().map(|r| r.volume.clone()).collect();
    let (volume, volume_grids, volume_not_compared) = match (volume_a, volume_b) {
        (Ok(va), Ok(vb)) => match compare_curves(&va, &vb, a, b) {
            Some((c, g)) => (Some(c), g, None),
            None => (
                None,
                Grids::default(),
                Some("the runs share no range of permeate volume".to_string()),
            ),
        },
        (Err(e), _) | (_, Err(e)) => (None, Grids::default(), Some(e)),
    };
    Ok((
        CompareSummary {
            build: provenance::BUILD.to_string(),
            stage: opts.stage.clone(),
            window: opts.window,
            labels: opts.labels.clone(),
            runs: [names(a), names(b)],
            runs_made_by: [a, b].map(|g| g.iter().map(|r| r.made_by.clone()).collect()),
            time,
            volume,
            volume_not_compared,
        },
        [time_grids, volume_grids],
    ))
}

/// The grid, both means and every run on it, for the CSV files and the plots.
#[derive(Debug, Clone, Default)]
pub struct Grids {
    pub x: Vec<f64>,
    pub mean: [Vec<(f64, f64)>; 2],
    pub runs: [Vec<Vec<(f64, f64)>>; 2],
}

fn compare_curves(
    ca: &[Vec<(f64, f64)>],
    cb: &[Vec<(f64, f64)>],
    a: &[RunCurve],
    b: &[RunCurve],
) -> Option<(Comparison, Grids)> {
    let all: Vec<&[(f64, f64)]> = ca.iter().chain(cb).map(Vec::as_slice).collect();
    // Finer than any run's own rows, so the grid adds no smoothing of its own.
    let n = 2 * all.iter().map(|c| c.len()).max().unwrap_or(1);
    let grid = common_grid(&all, n)?;
    let runs_a: Vec<_> = ca.iter().map(|c| on_grid(c, &grid)).collect();
    let runs_b: Vec<_> = cb.iter().map(|c| on_grid(c, &grid)).collect();
    let mean_a = pointwise_mean(&runs_a);
    let mean_b = pointwise_mean(&runs_b);
    let mut pairs = Vec::new();
    for (ra, pa) in a.iter().zip(&runs_a) {
        for (rb, pb) in b.iter().zip(&runs_b) {
            pairs.push(PairCrossings {
                a: ra.dir.display().to_string(),
                b: rb.dir.display().to_string(),
                crossings: crossings(pa, pb),
            });
        }
    }
    let comparison = Comparison {
        range: [grid[0], *grid.last()?],
        means: crossings(&mean_a, &mean_b),
        pairs,
    };
    Some((
        comparison,
        Grids {
            x: grid,
            mean: [mean_a, mean_b],
            runs: [runs_a, runs_b],
        },
    ))
}

/// Writes the CSV files, `compare.json` and the plots into `out`.
pub fn write(out: &Path, summary: &CompareSummary, grids: &[Grids; 2]) -> anyhow::Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let [la, lb] = &summary.labels;
    for (grids, file, x_name) in [
        (&grids[0], "compare_time.csv", "t"),
        (&grids[1], "compare_volume.csv", "permeate_volume"),
    ] {
        if grids.x.is_empty() {
            continue;
        }
        let mut w = csv::Writer::from_path(out.join(file))?;
        let mut header = vec![
            x_name.to_string(),
            format!("mean_{la}"),
            format!("mean_{lb}"),
        ];
        for (g, label) in [(0, la), (1, lb)] {
            header.extend((0..grids.runs[g].len()).map(|k| format!("{label}_{k}")));
        }
        w.write_record(&header)?;
        for (i, &x) in grids.x.iter().enumerate() {
            let mut rec = vec![
                format!("{x:.10e}"),
                format!("{:.10e}", grids.mean[0][i].1),
                format!("{:.10e}", grids.mean[1][i].1),
            ];
            for g in 0..2 {
                rec.extend(grids.runs[g].iter().map(|r| format!("{:.10e}", r[i].1)));
            }
            w.write_record(&rec)?;
        }
        w.flush()?;
    }
    std::fs::write(
        out.join("compare.json"),
        serde_json::to_string_pretty(summary)? + "\n",
    )?;
    const LIGHT: [RGBColor; 2] = [RGBColor(158, 202, 225), RGBColor(252, 174, 145)];
    const DARK: [RGBColor; 2] = [RGBColor(8, 81, 156), RGBColor(165, 15, 21)];
    for (grids, file, scale, x_label) in [
        (
            &grids[0],
            "compare_flux_time.png",
            1e6,
            "t since the stage began (µs)",
        ),
        (
            &grids[1],
            "compare_flux_volume.png",
            1e6,
            "V since the stage began (µm)",
        ),
    ] {
        if grids.x.is_empty() {
            continue;
        }
        let labels: Vec<Vec<String>> = (0..2)
            .map(|g| {
                (0..grids.runs[g].len())
                    .map(|k| run_label(&summary.labels[g], Path::new(&summary.runs[g][k])))
                    .collect()
            })
            .collect();
        let mean_labels = [
            format!("{la}: mean of {}", grids.runs[0].len()),
            format!("{lb}: mean of {}", grids.runs[1].len()),
        ];
        let mut series = Vec::new();
        for g in 0..2 {
            for (k, r) in grids.runs[g].iter().enumerate() {
                series.push(Series {
                    label: &labels[g][k],
                    points: r.iter().map(|&(x, y)| (x * scale, y)).collect(),
                    color: LIGHT[g],
                });
            }
        }
        for g in 0..2 {
            series.push(Series {
                label: &mean_labels[g],
                points: grids.mean[g].iter().map(|&(x, y)| (x * scale, y)).collect(),
                color: DARK[g],
            });
        }
        line_plot(
            &out.join(file),
            &format!("permeate flux: {la} against {lb}"),
            x_label,
            "J (m/s)",
            &series,
            false,
        )?;
    }
    Ok(())
}

/// A run's name in the plots' legends: its directory's name, after its group's label
/// unless one of the name's parts (split at `_`, `-`, spaces) is that label ("3d_s1", not
/// "3d 3d_s1"; "B BATCH_s1").
fn run_label(group: &str, dir: &Path) -> String {
    let name = dir
        .file_name()
        .map_or(dir.as_os_str(), |n| n)
        .to_string_lossy();
    if name.split(['_', '-', ' ']).any(|part| part == group) {
        name.into_owned()
    } else {
        format!("{group} {name}")
    }
}

/// The printed account: both means at each whole µs, then the crossings.
pub fn describe(summary: &CompareSummary, grids: &[Grids; 2]) -> String {
    let [la, lb] = &summary.labels;
    let mut s = String::new();
    for g in 0..2 {
        s += &format!(
            "{}: {} run(s): {}\n",
            summary.labels[g],
            summary.runs[g].len(),
            summary.runs[g].join(", ")
        );
    }
    // The physics changes with the code: runs made from more than one code are named (by
    // the builds, one per code), and runs that cannot tell are counted.
    let mut builds: Vec<&str> = summary
        .runs_made_by
        .iter()
        .flatten()
        .flatten()
        .map(|stamp| provenance::build_of(stamp))
        .filter(|b| !provenance::untold(b))
        .collect();
    builds.sort_unstable_by_key(|b| (provenance::code_of(b), *b));
    builds.dedup_by_key(|b| provenance::code_of(b));
    if builds.len() > 1 {
        s += &format!(
            "note: the runs were made from {} versions of the code, by {}\n",
            builds.len(),
            builds.join(", ")
        );
    }
    let untold = summary
        .runs_made_by
        .iter()
        .flatten()
        .filter(|m| {
            m.iter()
                .any(|s| provenance::untold(provenance::build_of(s)))
        })
        .count();
    if untold > 0 {
        s += &format!(
            "note: {untold} run(s) were made by a build whose code cannot be told (edited, with no hash of the edits in its stamp, or outside git): it may be any version\n"
        );
    }
    let unstamped = summary
        .runs_made_by
        .iter()
        .flatten()
        .filter(|m| m.is_empty())
        .count();
    if unstamped > 0 {
        s += &format!(
            "note: {unstamped} run(s) name no build (no stamps in scenario.toml: made before they were, or not by foulsim run)\n"
        );
    }
    s += &format!(
        "stage {}, smoothed over {:.3} µs, common time since the stage began {:.3} … {:.3} µs\n",
        summary.stage.as_deref().unwrap_or("(each run's first)"),
        summary.window * 1e6,
        summary.time.range[0] * 1e6,
        summary.time.range[1] * 1e6
    );
    let t = &grids[0];
    let whole: Vec<f64> = (1..)
        .map(|k| k as f64 * 1e-6)
        .skip_while(|&x| x < summary.time.range[0])
        .take_while(|&x| x <= summary.time.range[1])
        .collect();
    s += &format!(
        "{:>8} {:>12} {:>12}\n",
        "t (µs)",
        format!("mean {la}"),
        format!("mean {lb}")
    );
    for &x in &whole {
        s += &format!(
            "{:>8.1} {:>12.4} {:>12.4}\n",
            x * 1e6,
            interpolate(&t.mean[0], x).unwrap_or(f64::NAN),
            interpolate(&t.mean[1], x).unwrap_or(f64::NAN)
        );
    }
    let list = |c: &[Crossing], unit: &str, scale: f64| -> String {
        if c.is_empty() {
            return "none".into();
        }
        c.iter()
            .map(|c| {
                format!(
                    "at {:.3} {unit}, J = {:.4} m/s ({la} {} {lb})",
                    c.x * scale,
                    c.flux,
                    if c.a_falls_below {
                        "falls below"
                    } else {
                        "rises above"
                    }
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    s += &format!(
        "crossings of the means in time: {}\n",
        list(&summary.time.means, "µs", 1e6)
    );
    match &summary.volume {
        Some(v) => {
            s += &format!(
                "crossings of the means against permeate volume ({:.3} … {:.3} µm): {}\n",
                v.range[0] * 1e6,
                v.range[1] * 1e6,
                list(&v.means, "µm", 1e6)
            )
        }
        None => {
            s += &format!(
                "against permeate volume: not compared ({})\n",
                summary.volume_not_compared.as_deref().unwrap_or("no range")
            )
        }
    }
    let crossed = summary
        .time
        .pairs
        .iter()
        .filter(|p| !p.crossings.is_empty())
        .count();
    s += &format!(
        "single pairs that cross in time: {crossed} of {}\n",
        summary.time.pairs.len()
    );
    for p in &summary.time.pairs {
        s += &format!("  {} × {}: {}\n", p.a, p.b, list(&p.crossings, "µs", 1e6));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_is_labelled_by_its_directory_with_the_group_only_where_it_is_missing() {
        assert_eq!(run_label("3d", Path::new("/runs/3d_s1")), "3d_s1");
        assert_eq!(run_label("3d", Path::new("/runs/seed1")), "3d seed1");
        assert_eq!(run_label("2.5d", Path::new("d9_2.5d_s2")), "d9_2.5d_s2");
        assert_eq!(run_label("2.5d", Path::new("dm2.5_s2")), "2.5d dm2.5_s2");
        assert_eq!(run_label("B", Path::new("x/BATCH_s1")), "B BATCH_s1");
    }
}
