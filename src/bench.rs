//! `foulsim bench`: the time of one clean fluid step on a scenario's grid (default the
//! paper's 144 × 72 × 72), with 1 and 2 threads, for the paper's plain scheme (1 viscous
//! sub-step) and the default automatic sub-steps. Reports the median over the timed steps
//! (the machines are shared and noisy: the median resists outliers). With `coupled`, the
//! step carries the scenario's initial suspension: fluid, profiles, exchange and the
//! particles' sub-steps together (the feed's births are left out, so the count is fixed).

use std::time::Instant;

use serde::Serialize;

use crate::config::{load_scenario, setup::Setup};
use crate::model::Model;

#[derive(Debug, Clone, Serialize)]
pub struct BenchResult {
    pub scenario: String,
    pub grid: [usize; 3],
    pub threads: usize,
    pub viscous_substeps: u32,
    /// Particles in the box (0 for the clean step).
    pub particles: usize,
    pub steps: usize,
    pub median_ms_per_step: f64,
    pub min_ms_per_step: f64,
    pub ns_per_cell_step: f64,
}

/// Times `steps` steps (after 3 warm-up steps) of `scenario` with `threads` threads and
/// `substeps` viscous sub-steps (0 = automatic), clean or (`coupled`) with the initial
/// suspension.
pub fn bench_step(
    scenario: &str,
    sets: &[String],
    threads: usize,
    substeps: u32,
    steps: usize,
    coupled: bool,
) -> anyhow::Result<BenchResult> {
    let mut sets = sets.to_vec();
    sets.push(format!("numerics.viscous_substeps={substeps}"));
    let setup = Setup::new(load_scenario(scenario, &sets)?);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let particles = if coupled {
        crate::coupling::placement::initial_particles(&setup.scenario)?
    } else {
        Vec::new()
    };
    let count = particles.len();
    pool.install(|| {
        let mut model = if coupled {
            Model::with_particles(setup, particles)
        } else {
            Model::new(setup)
        };
        for _ in 0..3 {
            model.step(1.0);
        }
        let mut times: Vec<f64> = (0..steps)
            .map(|_| {
                let t = Instant::now();
                model.step(1.0);
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        times.sort_by(f64::total_cmp);
        let median = times[times.len() / 2];
        let g = &model.fluid.grid;
        Ok(BenchResult {
            scenario: model.setup.scenario.name.clone(),
            grid: [g.nx, g.ny, g.nz],
            threads,
            viscous_substeps: model.setup.substeps.count,
            particles: count,
            steps,
            median_ms_per_step: median,
            min_ms_per_step: times[0],
            ns_per_cell_step: median * 1e6 / g.cells() as f64,
        })
    })
}
