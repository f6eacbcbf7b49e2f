//! Criterion: one GPU step (grid, prefix sum, scatter, density, forces, integrate) at
//! 10k and 100k particles, including the wait for the device; and what leaving out a
//! feature the scene does not use saves: the same 10k block with a central-force phase
//! that never switches on while timed, so its code is compiled in. Skips without an
//! adapter.

use criterion::{Criterion, criterion_group, criterion_main};
use sphview::gpu::{Context, GpuSolver};
use sphview::scene::init;
use sphview::sim::params::Params;
use sphview::sim::solver::Solver;
use sphview::study::bench;
use std::sync::Arc;

fn gpu_step(c: &mut Criterion) {
    let ctx = match Context::new() {
        Ok(ctx) => Arc::new(ctx),
        Err(e) => {
            eprintln!("skipping the GPU bench: {e}");
            return;
        }
    };
    for n in [10_000, 100_000] {
        let scene = bench::block(n).expect("bench scene");
        let points = init::lattice_points(&scene);
        let mut s = GpuSolver::new(ctx.clone(), Params::new(&scene), &points).expect("gpu solver");
        c.bench_function(&format!("gpu step {} particles", points.len()), |b| b.iter(|| s.advance(1).expect("step")));
    }
    let scene = bench::block_with_dormant_central_force(10_000).expect("bench scene");
    let points = init::lattice_points(&scene);
    let mut s = GpuSolver::new(ctx.clone(), Params::new(&scene), &points).expect("gpu solver");
    c.bench_function(&format!("gpu step {} particles, central-force code compiled in", points.len()), |b| {
        b.iter(|| s.advance(1).expect("step"))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = gpu_step
}
criterion_main!(benches);
