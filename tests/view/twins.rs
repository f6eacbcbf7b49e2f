//! The compute splats (shaders/view/water_splats.wgsl, impostor_splats.wgsl) against
//! their CPU twins (src/view/render/footprint.rs) on a jittered ball, turned: the same
//! pixels covered (but for ≤ 0.5 % where a pixel's centre lies on a footprint's rim,
//! within rounding), the nearest distance to 1e-5 relative.

use crate::support;
use crate::water::{SIZE, ball, drawn};
use rand::{Rng, SeedableRng};
use sphview::gpu::Context;
use sphview::scene::Scene;
use sphview::sim::params::Params;
use sphview::sim::state::State;
use sphview::view::render::footprint::{SplatView, depth_splats, impostor_splats, thickness_splats};
use sphview::view::render::{Renderer, Show};

fn jittered_ball() -> (Params, State) {
    let params = Params::new(&Scene::builtin_default().with_particles(4000).expect("a valid scaled scene"));
    let mut s = ball(&params);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(19);
    let jitter = 0.4 * params.spacing as f32;
    for p in &mut s.pos {
        p.iter_mut().for_each(|x| *x += rng.random_range(-jitter..jitter));
    }
    (params, s)
}

/// Draws `s` in `show` and reads back the buffers `of` names, with the view drawn.
fn splats<const N: usize>(
    ctx: &Context,
    params: &Params,
    s: &State,
    show: Show,
    of: impl Fn(&Renderer) -> Option<[&wgpu::Buffer; N]>,
) -> ([Vec<u32>; N], SplatView) {
    let mut out = None;
    drawn(ctx, params, s, show, false, 0.7, |r, f| {
        let bufs = of(r).expect("the frame made its splats");
        let read = bufs.map(|b| {
            let bytes = ctx.read(b, 0, b.size()).expect("read back");
            bytemuck::cast_slice::<u8, u32>(&bytes).to_vec()
        });
        out = Some((read, SplatView::new(&r.globals(f, SIZE), SIZE)));
    });
    out.expect("drawn")
}

/// The nearest distances (inverted bits) of the GPU and the CPU agree; returns the
/// pixels both cover.
fn same_nearest(gpu: &[u32], cpu: &[u32], what: &str) -> Vec<usize> {
    let covered = cpu.iter().filter(|&&b| b != 0).count();
    let rim = gpu.iter().zip(cpu).filter(|(g, c)| (**g == 0) != (**c == 0)).count();
    let both: Vec<usize> = (0..cpu.len()).filter(|&k| gpu[k] != 0 && cpu[k] != 0).collect();
    let worst = both
        .iter()
        .map(|&k| {
            let (g, c) = (f32::from_bits(!gpu[k]), f32::from_bits(!cpu[k]));
            ((g - c) / c).abs()
        })
        .fold(0.0f32, f32::max);
    println!("{what}: {covered} pixels covered, {rim} covered by one side only, worst relative difference {worst:e}");
    assert!(covered > 2000, "{what}: the ball covers the picture: {covered} pixels");
    assert!(rim * 200 <= covered, "{what}: {rim} of {covered} pixels covered by one side only");
    assert!(worst <= 1e-5, "{what}: nearest distance differs by {worst:e}");
    both
}

/// The particles view's splats: the nearest distance as above, the same owner on
/// ≥ 99.5 % of the pixels both cover (two spheres' distances within rounding of each
/// other may be ordered differently), and the same bounds of the pixels covered.
#[test]
fn the_impostor_splats_are_their_cpu_twins() {
    let Some(ctx) = support::gpu::context() else { return };
    let (params, s) = jittered_ball();
    let ([dist, owner, bounds], view) = splats(&ctx, &params, &s, Show::Particles, |r| r.impostor_splats());
    let cpu = impostor_splats(&view, &s.pos);
    let both = same_nearest(&dist, &cpu.bits, "impostors");
    let same = both.iter().filter(|&&k| owner[k] == cpu.owner[k]).count();
    println!("impostors: {same} of {} pixels with the same owner", both.len());
    assert!(same * 1000 >= 995 * both.len(), "owners agree on {same} of {} pixels", both.len());
    let unpack = |b: &[u32]| [!b[0], !b[1], b[2], b[3]];
    println!("impostors: bounds {:?} (CPU {:?})", unpack(&bounds), unpack(&cpu.bounds));
    assert_eq!(unpack(&bounds), unpack(&cpu.bounds), "the covered pixels' bounds");
}

/// The water view's splats: the nearest distance as above, and the thickness sums to 1
/// unit (1/4096 of a weight) per particle a grid pixel sums.
#[test]
fn the_water_splats_are_their_cpu_twins() {
    let Some(ctx) = support::gpu::context() else { return };
    let (params, s) = jittered_ball();
    let (gpu, view) = splats(&ctx, &params, &s, Show::Water, |r| r.water_splats());
    let [dist, thick] = gpu;
    let (cpu_dist, cpu_thick) = (depth_splats(&view, &s.pos), thickness_splats(&view, &s.pos));
    assert_eq!((dist.len(), thick.len()), (cpu_dist.len(), cpu_thick.len()));
    same_nearest(&dist, &cpu_dist, "depth");

    // Particles a grid pixel sums: its weight over the smallest one a disc adds (e^-4.5).
    let floor = (-4.5f32).exp() * 4096.0;
    let sums = thick.iter().zip(&cpu_thick).filter(|(g, c)| **g != 0 || **c != 0).count();
    let off = thick
        .iter()
        .zip(&cpu_thick)
        .filter(|(g, c)| g.abs_diff(**c) as f32 > (**c as f32 / floor).ceil().max(1.0))
        .count();
    println!("thickness: {sums} grid pixels summed, {off} beyond a unit per particle");
    assert!(sums > 1000, "the ball has thickness: {sums} grid pixels");
    assert!(off * 200 <= sums, "{off} of {sums} thickness sums differ beyond a unit per particle");
}
