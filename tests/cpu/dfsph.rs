//! DFSPH on the CPU (docs/model.md, incompressible solver).

use crate::support::scenes::{SceneToml, laplacian};
use sphview::scene::Scene;
use sphview::scene::init;
use sphview::sim::cpu::CpuSolver;
use sphview::sim::params::Params;
use sphview::sim::real::Real;

fn tank(dt: f64) -> Scene {
    SceneToml::new(2)
        .set("duration", 2.0)
        .set("dt", dt)
        .set("v_max", "off")
        .set("container.max", [0.4, 0.5])
        .set("container.corner_radius", std::env::var("CR").map_or(0.01, |v| v.parse().unwrap()))
        .set("fluid.spacing", 0.01)
        .set("fluid.rest_density", 1000.0)
        .block(&[0.0, 0.0], &[0.4, 0.3])
        .set("sph.h", 0.013)
        .set("sph.kernel", "bspline")
        .set("sph.solver", "dfsph")
        .set("sph.viscosity", laplacian(std::env::var("MU").map_or(0.001, |v| v.parse().unwrap())))
        .set("timeline.gravity", [[0.0, std::env::var("G").map_or(9.81, |v| v.parse().unwrap())]])
        .set("wall.density", std::env::var("NOWALL").is_err())
        .set("sph.dfsph.density_error", std::env::var("DE").map_or(0.001, |v| v.parse().unwrap()))
        .set("sph.dfsph.divergence_error", std::env::var("VE").map_or(0.001, |v| v.parse().unwrap()))
        .scene("dfsph tank")
}

fn solver<R: Real>(s: &Scene) -> CpuSolver<R> {
    CpuSolver::new(Params::new(s), &init::lattice_points(s))
}

#[test]
fn explore_tank() {
    let s = tank(std::env::var("DT").map_or(0.004, |v| v.parse().unwrap()));
    let mut sv = solver::<f64>(&s);
    let mut t_out = 0.0;
    while sv.time < 2.0 - 1e-12 {
        t_out += if sv.step < 40 { 0.004 } else { 0.1 };
        while sv.time < t_out - 1e-12 {
            sv.step_to(Some(t_out));
        }
        let p = &sv.particles;
        let vmax = p.vel.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let top = p.pos.iter().map(|x| x.y).fold(0.0, f64::max);
        let f = p.vel.iter().position(|v| v.norm() == vmax).unwrap();
        let nbs = sv.work.neighbours.of(f).len();
        println!("fastest at ({:.4}, {:.4}) v ({:.3e}, {:.3e}) rho {:.1} p {:.1} nb {nbs}", p.pos[f].x, p.pos[f].y, p.vel[f].x, p.vel[f].y, p.density[f], p.pressure[f]);
        let mean_rho = p.density.iter().sum::<f64>() / p.density.len() as f64;
        println!(
            "t {:.3} steps {} dt {:.2e} div {:?} dens {:?} capped {} vmax {:.2e} top {:.4} mean rho {:.2}",
            sv.time, sv.step, sv.solves.dt, sv.solves.divergence, sv.solves.density, sv.solves.capped, vmax, top, mean_rho
        );
    }
}

#[test]
fn explore_steps() {
    let s = tank(0.004);
    let mut sv = solver::<f64>(&s);
    for _ in 0..6 {
        sv.step();
        let p = &sv.particles;
        let (mut worst, mut at) = (0.0, 0);
        for (i, &r) in p.density.iter().enumerate() {
            if r > worst {
                worst = r;
                at = i;
            }
        }
        let vmax = p.vel.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let f = p.vel.iter().position(|v| v.norm() == vmax).unwrap();
        println!(
            "step {} dt {:.1e} dens {:?}\n  max rho {:.2} at {:?}; fastest {:.3} at {:?} rho {:.1}",
            sv.step, sv.solves.dt, sv.solves.density, worst, p.pos[at], vmax, p.pos[f], p.density[f]
        );
    }
}

#[test]
fn explore_wall() {
    let s = tank(0.004);
    let sv = solver::<f64>(&s);
    for y in [0.002, 0.003, 0.004, 0.0045, 0.005, 0.0055, 0.006, 0.008, 0.01, 0.015] {
        let x = sphview::sim::real::Vec3::new(0.2, y, 0.0);
        let g = sphview::sim::cpu::dfsph::wall_gradient(&sv.consts, x);
        let t = sv.consts.wall_table.as_ref().unwrap().share(&sv.consts.container, x);
        println!("y {y}: wall rho {:.2} fd grad {:?} table {:?}", sv.consts.wall_density(x), g, t.1 * 1000.0);
    }
}

#[test]
fn explore_free() {
    let s = SceneToml::new(2)
        .set("duration", 1.0)
        .set("dt", 0.004)
        .set("v_max", "off")
        .set("fluid.spacing", 0.01)
        .set("fluid.rest_density", 1000.0)
        .block(&[0.3, 0.3], &[0.7, 0.7])
        .set("sph.h", 0.013)
        .set("sph.kernel", "bspline")
        .set("sph.solver", "dfsph")
        .set("sph.viscosity", laplacian(0.001))
        .set("timeline.gravity", [[0.0, 0.0]])
        .scene("dfsph free");
    let mut sv = solver::<f64>(&s);
    for v in sv.particles.vel.iter_mut() {
        *v = sphview::sim::real::Vec3::new(0.1, 0.0, 0.0);
    }
    for (x, v) in sv.particles.pos.iter().zip(sv.particles.vel.iter_mut()) {
        if x.x > 0.5 { v.x = -0.1; }
    }
    for _ in 0..30 {
        sv.step();
        let p = &sv.particles;
        let vmax = p.vel.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let rmax = p.density.iter().copied().fold(0.0, f64::max);
        println!("step {} dt {:.1e} div {:?} dens {:?} vmax {:.3} rho max {:.1}", sv.step, sv.solves.dt, sv.solves.divergence, sv.solves.density, vmax, rmax);
    }
}

#[test]
fn explore_track() {
    let s = tank(0.004);
    let mut sv = solver::<f64>(&s);
    let pts = init::lattice_points(&s);
    let ids: Vec<usize> = [[0.205, 0.005], [0.205, 0.015], [0.205, 0.025], [0.005, 0.005], [0.015, 0.005]]
        .iter()
        .map(|q| {
            let d = |p: &[f64; 3]| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
            (0..pts.len()).min_by(|&a, &b| d(&pts[a]).total_cmp(&d(&pts[b]))).unwrap()
        })
        .collect();
    for _ in 0..8 {
        sv.step();
        let p = &sv.particles;
        let mut line = format!("step {} dt {:.1e} it {}:", sv.step, sv.solves.dt, sv.solves.density.iterations);
        for &id in &ids {
            let i = p.id.iter().position(|&x| x as usize == id).unwrap();
            line += &format!(" | y {:.5} vy {:+.3} rho {:.1} p {:.0} wall {:.1}", p.pos[i].y, p.vel[i].y, p.density[i], p.pressure[i], sv.consts.wall_density(p.pos[i]));
        }
        println!("{line}");
    }
}

#[test]
fn explore_first_kick() {
    // The floor row after one step: who moves sideways, and what their sums are at t = 0.
    let s = tank(std::env::var("DT").map_or(0.004, |v| v.parse().unwrap()));
    let mut sv = solver::<f64>(&s);
    sv.step();
    let p = &sv.particles;
    let mut rows: Vec<usize> = (0..p.pos.len()).filter(|&i| p.pos[i].y < 0.0075 || p.pos[i].y > 0.2925).collect();
    rows.sort_by(|&a, &b| p.pos[a].x.total_cmp(&p.pos[b].x));
    for &i in rows.iter().filter(|&&i| p.vel[i].x.abs() > 0.01 || p.pos[i].x > 0.36 || p.pos[i].x < 0.04) {
        let g = sphview::sim::cpu::dfsph::wall_gradient(&sv.consts, p.pos[i]);
        println!(
            "x {:.4} y {:.4} v ({:+.4}, {:+.4}) rho {:.2} p {:.0} wallrho {:.1} wallgrad ({:.0}, {:.0}) nb {}",
            p.pos[i].x, p.pos[i].y, p.vel[i].x, p.vel[i].y, p.density[i], p.pressure[i],
            sv.consts.wall_density(p.pos[i]), g.x, g.y, sv.work.neighbours.of(i).len()
        );
    }
}
