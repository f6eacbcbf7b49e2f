//! The GPU surface passes against their CPU twins (src/surface/): marching spheres (3D)
//! and the level curve (2D) from the same positions, the overflow of a small surfel
//! buffer, and the sensor in a settled column.

use crate::support;
use crate::support::surface::*;
use sphview::gpu::GpuSolver;
use sphview::gpu::surface::{GUARD_WORD, Options, SurfacePasses};
use sphview::sim::params::Params;
use sphview::sim::solver::Solver;
use sphview::surface::field::Cloud;
use sphview::surface::sensor::{self, Motion, Quantity, SensorParams, SliceFrame};
use sphview::surface::{Preset, SurfaceParams, Surfel, carriers, curve, spheres, spray};

fn solver(ctx: &std::sync::Arc<sphview::gpu::Context>, p: &Params, pts: &[[f32; 3]]) -> GpuSolver {
    let points: Vec<[f64; 3]> = pts.iter().map(|q| q.map(f64::from)).collect();
    match GpuSolver::new(ctx.clone(), p.clone(), &points) {
        Ok(s) => s,
        Err(e) => panic!("gpu solver: {e}"),
    }
}

/// Counts within 1 %, and every GPU surfel within 1e-4 h of a CPU one (and back).
fn agree(gpu: &[Surfel], cpu: &[Surfel], h: f64) {
    let (g, c) = (gpu.len() as f64, cpu.len() as f64);
    assert!(c > 100.0, "too few CPU surfels to compare: {c}");
    assert!((g - c).abs() <= 0.01 * c, "GPU {g} surfels, CPU {c}");
    let pos = |s: &[Surfel]| s.iter().map(|x| x.pos).collect::<Vec<_>>();
    for (a, b, what) in [(gpu, cpu, "GPU→CPU"), (cpu, gpu, "CPU→GPU")] {
        let d = nearest_distances(&pos(a), &pos(b), h);
        let far = d.iter().filter(|&&x| x > 1e-4 * h).count();
        let worst = d.iter().cloned().fold(0.0, f64::max);
        println!("{what}: worst nearest distance {:.2e} h, {far} beyond 1e-4 h", worst / h);
        assert!(far as f64 <= (g - c).abs(), "{what}: {far} surfels beyond 1e-4 h (worst {:.2e} h)", worst / h);
    }
}

#[test]
fn marching_spheres_match_the_cpu_twin() {
    let Some(ctx) = support::gpu::context() else { return };
    let (p, pts) = shell_ball(0.3, 0.05);
    let gs = solver(&ctx, &p, &pts);
    for preset in [Preset::Fluid, Preset::Thesis] {
        let sp = preset.params();
        let passes = SurfacePasses::new(&gs, &sp, &Options::default()).unwrap();
        passes.run(&gs).unwrap();
        let gpu = passes.read_surfels(&ctx).unwrap();
        assert_eq!(passes.overflow(&ctx).unwrap(), 0);
        assert_eq!(passes.read_indirect(&ctx).unwrap(), [4, gpu.len() as u32, 0, 0]);
        let cloud = Cloud::<f32>::new(&p, &sp, &pts);
        let cpu = spheres::extract(&cloud, &sp).unwrap();
        // The same particles carry a template, and the interior does not.
        let carriers = carriers::extract(&cloud.carries).len();
        println!("{preset:?}: {carriers} of {} particles carry a template", pts.len());
        assert_eq!(passes.carriers(&ctx).unwrap() as usize, carriers);
        assert!(carriers < pts.len() * 3 / 4, "{carriers} of {} carry a template", pts.len());
        agree(&gpu, &cpu, p.h);
    }
}

#[test]
fn level_curve_matches_the_cpu_twin() {
    let Some(ctx) = support::gpu::context() else { return };
    let (p, pts) = points(&layer(2, 0.3));
    let gs = solver(&ctx, &p, &pts);
    for preset in [Preset::Fluid, Preset::Thesis] {
        let sp = SurfaceParams { resolution: 300, ..preset.params() };
        let passes = SurfacePasses::new(&gs, &sp, &Options::default()).unwrap();
        passes.run(&gs).unwrap();
        let gpu = passes.read_surfels(&ctx).unwrap();
        let cpu = curve::extract(&Cloud::<f32>::new(&p, &sp, &pts), &sp).unwrap();
        println!("{preset:?}");
        agree(&gpu, &cpu, p.h);
        assert!(gpu.iter().all(|s| s.pos[2] == 0.0 && s.normal[2] == 0.0));
    }
}

#[test]
fn a_full_surfel_buffer_counts_the_overflow_and_writes_nothing_past_its_end() {
    let Some(ctx) = support::gpu::context() else { return };
    let (p, pts) = shell_ball(0.3, 0.05);
    let sp = SurfaceParams::default();
    let gs = solver(&ctx, &p, &pts);
    let (capacity, guard) = (100, 64);
    let passes = SurfacePasses::new(&gs, &sp, &Options { capacity: Some(capacity), guard, sensor: None }).unwrap();
    passes.run(&gs).unwrap();
    let cpu = spheres::extract(&Cloud::<f32>::new(&p, &sp, &pts), &sp).unwrap();
    let over = passes.overflow(&ctx).unwrap();
    assert!(over as usize + capacity as usize >= cpu.len() * 99 / 100, "overflow {over}, CPU {}", cpu.len());
    assert_eq!(passes.read_indirect(&ctx).unwrap()[1], capacity);
    let raw = passes.read_raw(&ctx).unwrap();
    assert_eq!(raw.len(), 8 * (capacity + guard) as usize);
    assert!(raw[8 * capacity as usize..].iter().all(|&w| w == GUARD_WORD), "a pass wrote into the guard region");
    let kept = passes.read_surfels(&ctx).unwrap();
    let d = nearest_distances(
        &kept.iter().map(|s| s.pos).collect::<Vec<_>>(),
        &cpu.iter().map(|s| s.pos).collect::<Vec<_>>(),
        p.h,
    );
    assert!(d.iter().all(|&x| x <= 1e-4 * p.h), "a kept surfel is not a CPU surfel");
}

fn sensor_samples(ctx: &sphview::gpu::Context, gs: &GpuSolver, ssp: SensorParams) -> (Vec<[f32; 4]>, Vec<[f32; 4]>) {
    let sp = SurfaceParams::default();
    let passes = SurfacePasses::new(gs, &sp, &Options { sensor: Some(ssp), ..Default::default() }).unwrap();
    passes.run(gs).unwrap();
    let gpu = passes.read_samples(ctx).unwrap();
    let f = gs.fields().unwrap();
    let p = gs.params();
    let c = &p.container;
    let frame = SliceFrame::new(&ssp, p.dim, (c.centre - c.half).to_f64(), (c.centre + c.half).to_f64()).unwrap();
    let cloud = Cloud::<f32>::new(p, &sp, &f.pos);
    let cpu = sensor::sample(&cloud, &frame, ssp.quantity, &Motion { vel: &f.vel, accel: &f.accel });
    (gpu, cpu)
}

/// Same samples up to f32 rounding: 1e-4 of the channel's largest magnitude.
fn close(gpu: &[[f32; 4]], cpu: &[[f32; 4]]) {
    assert_eq!(gpu.len(), cpu.len());
    for ch in 0..4 {
        let scale = cpu.iter().map(|s| s[ch].abs()).fold(0.0f32, f32::max).max(1e-30);
        let worst = gpu.iter().zip(cpu).map(|(g, c)| (g[ch] - c[ch]).abs()).fold(0.0f32, f32::max);
        assert!(worst <= 1e-4 * scale, "channel {ch}: GPU and CPU differ by {worst} (scale {scale})");
    }
}

#[test]
fn sensor_in_a_column_matches_the_cpu_and_pressure_grows_with_depth() {
    let Some(ctx) = support::gpu::context() else { return };
    let (p, pts) = points(&column());
    let mut gs = solver(&ctx, &p, &pts);
    // At rest: every speed is exactly 0.
    let k = 40;
    let speed = SensorParams { k, quantity: Quantity::Speed, ..Default::default() };
    let (gpu, cpu) = sensor_samples(&ctx, &gs, speed);
    assert!(gpu.iter().chain(&cpu).all(|s| s[0] == 0.0 && s[1] == 0.0 && s[2] == 0.0));
    gs.advance(1500).unwrap();
    let particles = gs.fields().unwrap().pos;
    for quantity in [Quantity::Pressure, Quantity::Density, Quantity::Speed, Quantity::Acceleration] {
        let (gpu, cpu) = sensor_samples(&ctx, &gs, SensorParams { k, quantity, ..Default::default() });
        close(&gpu, &cpu);
        // A corner farther than the support from every particle reads exactly 0.
        let c = &p.container;
        let frame = SliceFrame::new(
            &SensorParams { k, ..Default::default() },
            2,
            (c.centre - c.half).to_f64(),
            (c.centre + c.half).to_f64(),
        )
        .unwrap();
        let side = (k + 1) as usize;
        let corners: Vec<[f32; 3]> =
            (0..side * side).map(|t| frame.corner((t % side) as u32, (t / side) as u32)).collect();
        let gaps = nearest_distances(&corners, &particles, p.support);
        for (t, s) in gpu.iter().enumerate() {
            if gaps[t] >= p.support {
                assert_eq!(*s, [0.0; 4], "corner {t} is outside the fluid");
            }
        }
        if quantity == Quantity::Pressure {
            // Row means inside the fluid, away from the floor and the surface (as tests/cpu/surface.rs).
            let (ys, ps): (Vec<f64>, Vec<f64>) = (0..side)
                .map(|j| {
                    (
                        0.6 * j as f64 / k as f64,
                        (0..side).map(|i| f64::from(gpu[j * side + i][0])).sum::<f64>() / side as f64,
                    )
                })
                .filter(|&(y, _)| y > 2.0 * p.support && y < 0.4 - 2.0 * p.support)
                .unzip();
            let (slope, r2) = fit(&ys, &ps);
            println!("dp/dy = {slope:.0} (hydrostatic −ρ0 g = {:.0}), R² = {r2:.3}", -p.rest_density * 9.81);
            assert!(slope < 0.0 && r2 >= 0.6, "pressure does not grow with depth: slope {slope}, R² {r2}");
        }
    }
}

#[test]
fn spray_matches_the_cpu_twin() {
    let Some(ctx) = support::gpu::context() else { return };
    for (dim, (p, pts, lone)) in [(3, ball_and_drop()), (2, layer_and_drop())] {
        let gs = solver(&ctx, &p, &pts);
        for preset in [Preset::Fluid, Preset::Thesis] {
            let sp = SurfaceParams { resolution: 300, ..preset.params() };
            let passes = SurfacePasses::new(&gs, &sp, &Options::default()).unwrap();
            passes.run(&gs).unwrap();
            let cloud = Cloud::<f32>::new(&p, &sp, &pts);
            let drops = passes.read_droplets(&ctx).unwrap();
            assert_eq!(drops, spray::extract(&cloud), "{dim}D {preset:?}");
            assert_eq!(drops.len(), 1);
            let gpu = passes.read_surfels(&ctx).unwrap();
            assert_eq!(within(&gpu, pts[lone], 1.5 * p.support), 0, "{dim}D {preset:?}: surfels around the drop");
            let cpu = if dim == 3 { spheres::extract(&cloud, &sp) } else { curve::extract(&cloud, &sp) };
            println!("{dim}D {preset:?}");
            agree(&gpu, &cpu.unwrap(), p.h);
        }
    }
}
