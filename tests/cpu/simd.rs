//! Every build of the CPU step's hot loops that this CPU runs (picked at run time)
//! gives the same bits as the portable build, in f32 and f64, on the lane path (Müller
//! kernels, Laplacian viscosity) and the one-neighbour-at-a-time path (B-spline,
//! Monaghan viscosity).

use crate::support::scenes::shipped;
use sphview::scene::Scene;
use sphview::scene::init;
use sphview::sim::cpu::CpuSolver;
use sphview::sim::cpu::simd::Isa;
use sphview::sim::params::Params;
use sphview::sim::real::Real;

fn states_after<R: Real>(s: &Scene, isa: Isa, steps: usize) -> sphview::sim::state::State {
    let mut sv = CpuSolver::<R>::new(Params::new(s), &init::lattice_points(s));
    sv.isa = isa;
    (0..steps).for_each(|_| sv.step());
    sv.state()
}

#[test]
fn dispatched_and_portable_builds_agree_bit_for_bit() {
    let builds = Isa::available();
    assert_eq!(builds[0], Isa::portable());
    assert_eq!(*builds.last().expect("at least the portable build"), Isa::detect());
    if builds.len() == 1 {
        eprintln!("this CPU has no AVX2: only the portable build runs, nothing to compare");
    }
    for name in ["thesis-3d.toml", "dam-break-2d.toml"] {
        let s = shipped(name);
        for &isa in &builds[1..] {
            for steps in [1, 40] {
                let (a, b) = (states_after::<f32>(&s, Isa::portable(), steps), states_after::<f32>(&s, isa, steps));
                assert!(a == b, "{name}, f32, {steps} steps: {} and portable builds differ", isa.name());
            }
            let (a, b) = (states_after::<f64>(&s, Isa::portable(), 10), states_after::<f64>(&s, isa, 10));
            assert!(a == b, "{name}, f64: {} and portable builds differ", isa.name());
        }
    }
}
