//! The bench's physical-limit figures: every GPU pass of a plan has a compulsory
//! traffic model, and the device's copy bandwidth is measured.

use crate::support;
use sphview::sim::params::Params;
use sphview::sim::plan::{GpuPass, Plan};
use sphview::study::bench;

#[test]
fn every_planned_pass_has_a_traffic_model_that_grows_with_n() {
    let plan = Plan::of(&Params::new(&bench::block(1000).unwrap()));
    for listed in [0, 30] {
        for pass in plan.gpu_pass_sequence() {
            let (small, large) = (
                bench::compulsory_bytes(pass, 1000, 100, 1000 * listed),
                bench::compulsory_bytes(pass, 2000, 100, 2000 * listed),
            );
            assert!(small > 0 && large >= small, "{}: {small} → {large}", pass.name());
        }
    }
    // The lists' entries (4 bytes each) count where they are written and read; forces
    // then reads no cell starts.
    let (n, cells, listed) = (1000, 100, 30_000);
    let d = |l| bench::compulsory_bytes(GpuPass::Density, n, cells, l);
    assert_eq!(d(listed) - d(0), 4 * listed + 4 * n);
    let f = |l| bench::compulsory_bytes(GpuPass::Forces, n, cells, l);
    assert_eq!(f(listed) + 4 * (cells + 1), f(0) + 4 * listed);
    // Integrate reads and writes position and velocity: at least 4 vec4 per particle.
    assert!(bench::compulsory_bytes(GpuPass::Integrate, 1, 0, 0) >= 64);
}

#[test]
fn copy_bandwidth_is_measured() {
    let Some(ctx) = support::gpu::context() else { return };
    let bw = bench::copy_bandwidth(&ctx).unwrap();
    // Between a slow software adapter and well past any real memory system.
    assert!(bw > 1e7 && bw < 1e14, "{bw} B/s");
}

#[test]
fn known_cards_have_a_nominal_bandwidth_and_the_most_specific_name_wins() {
    let bw = |name| bench::nominal_bandwidth(name).map(|(b, _)| b);
    assert_eq!(bw("NVIDIA H100 80GB HBM3"), Some(3.35e12));
    assert_eq!(bw("NVIDIA H100 PCIe"), Some(2.0e12));
    assert_eq!(bw("NVIDIA H200"), Some(4.8e12));
    assert_eq!(bw("NVIDIA A100-SXM4-80GB"), Some(2.039e12));
    assert_eq!(bw("llvmpipe (LLVM 15.0.6, 256 bits)"), None);
}

#[test]
fn a_step_moves_the_sum_of_its_passes_bytes() {
    let plan = Plan::of(&Params::new(&bench::block(1000).unwrap()));
    let passes = plan.gpu_pass_sequence();
    for listed in [0, 5000 * 30] {
        let sum: u64 = passes.iter().map(|&p| bench::compulsory_bytes(p, 5000, 700, listed)).sum();
        assert_eq!(bench::step_bytes(passes.iter().copied(), 5000, 700, listed), sum);
        assert!(sum > bench::compulsory_bytes(GpuPass::Forces, 5000, 700, listed));
    }
}
