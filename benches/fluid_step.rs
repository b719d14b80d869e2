//! Criterion benchmark of one clean fluid step on the paper grid (144 × 72 × 72), the
//! paper's plain scheme (1 viscous sub-step) and the default automatic sub-steps, with the
//! global thread pool (set RAYON_NUM_THREADS=1 or 2). `foulsim bench` reports both thread
//! counts in one go.

use criterion::{criterion_group, criterion_main, Criterion};
use foulsim::config::{load_scenario, setup::Setup};
use foulsim::model::Model;

fn fluid_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("fluid_step_paper_grid");
    group.sample_size(10);
    for substeps in [1u32, 0] {
        let sets = vec![format!("numerics.viscous_substeps={substeps}")];
        let setup = Setup::new(load_scenario("clean-dm3", &sets).expect("built-in"));
        let label = format!("substeps_{}", setup.substeps.count);
        let mut model = Model::new(setup);
        group.bench_function(label, |b| b.iter(|| model.step(1.0)));
    }
    group.finish();
}

criterion_group!(benches, fluid_step);
criterion_main!(benches);
