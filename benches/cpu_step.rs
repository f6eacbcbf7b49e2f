//! One CPU step (f32, 3D dam break) at 1k, 10k and 100k particles with Müller's
//! kernels, the product's WCSPH model (`scenes/dam-break.toml`, scaled) at 10k and 100k,
//! and the DFSPH peer dam break (`scenes/experimental/peer-dam-break-dfsph.toml`, whose
//! steps vary in length: its run's simulated s per wall s is `sphview run`'s). Criterion
//! reports time per step; the throughput line is in particles, i.e. particle-steps/s.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sphview::scene::Scene;
use sphview::scene::init;
use sphview::sim::cpu::CpuSolver;
use sphview::sim::params::Params;

/// The shipped dam break's column (0.5 × 0.6 × 0.6 m) at the spacing that gives about
/// `n` particles, h = 2 × spacing.
fn dam_break(n: usize) -> Scene {
    let s = (0.18 / n as f64).cbrt();
    let text = format!(
        r#"
dimension = 3
duration = 1.0
dt = {dt}
[container]
min = [0.0, 0.0, 0.0]
max = [1.6, 1.0, 0.6]
corner_radius = 0.02
[fluid]
spacing = {s}
rest_density = 1000.0
[[fluid.block]]
min = [0.0, 0.0, 0.0]
max = [0.5, 0.6, 0.6]
[sph]
h = {h}
eos = {{ kind = "tait", b = 32143.0, gamma = 7.0 }}
viscosity = {{ kind = "laplacian", mu = 1.5 }}
"#,
        h = 2.0 * s,
        dt = 0.2 * s / 20.0,
    );
    Scene::parse(&text, "bench dam break").expect("a valid bench scene")
}

fn cpu_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("cpu_step_f32_dam_break_3d");
    group.sample_size(20);
    for n in [1_000, 10_000, 100_000] {
        let scene = dam_break(n);
        let points = init::lattice_points(&scene);
        let mut solver = CpuSolver::<f32>::new(Params::new(&scene), &points);
        // A few steps first, so the particles are sorted and moving.
        (0..10).for_each(|_| solver.step());
        group.throughput(Throughput::Elements(points.len() as u64));
        group.bench_function(format!("{}k", n / 1000), |b| b.iter(|| solver.step()));
    }
    group.finish();
}

/// A shipped scene, scaled to about `n` particles (`None`: as shipped).
fn shipped(path: &str, n: Option<usize>) -> Scene {
    let file = format!("{}/{path}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&file).expect("a shipped scene");
    let scene = Scene::parse(&text, &file).expect("a valid shipped scene");
    match n {
        Some(n) => scene.with_particles(n).expect("the scene scaled"),
        None => scene,
    }
}

/// Steps of `scene` after a few to sort the particles and set them moving.
fn bench_scene(group: &mut criterion::BenchmarkGroup<criterion::measurement::WallTime>, name: &str, scene: &Scene) {
    let points = init::lattice_points(scene);
    let mut solver = CpuSolver::<f32>::new(Params::new(scene), &points);
    (0..10).for_each(|_| solver.step());
    group.throughput(Throughput::Elements(points.len() as u64));
    group.bench_function(name, |b| b.iter(|| solver.step()));
}

fn cpu_step_product(c: &mut Criterion) {
    let mut group = c.benchmark_group("cpu_step_f32_product_dam_break_3d");
    group.sample_size(10);
    for n in [10_000, 100_000] {
        bench_scene(&mut group, &format!("{}k", n / 1000), &shipped("scenes/dam-break.toml", Some(n)));
    }
    group.finish();
}

fn cpu_step_dfsph(c: &mut Criterion) {
    let mut group = c.benchmark_group("cpu_step_f32_dfsph_peer_dam_break_3d");
    group.sample_size(10);
    bench_scene(&mut group, "8k", &shipped("scenes/experimental/peer-dam-break-dfsph.toml", None));
    group.finish();
}

criterion_group!(benches, cpu_step, cpu_step_product, cpu_step_dfsph);
criterion_main!(benches);
