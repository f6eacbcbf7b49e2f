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
        .set("sph.dfsph.relaxation", std::env::var("OMEGA").map_or(0.5, |v| v.parse().unwrap()))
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
    while sv.time < std::env::var("UNTIL").map_or(2.0, |v| v.parse().unwrap()) - 1e-12 {
        t_out += if sv.step < 40 { 0.004 } else { std::env::var("OUT").map_or(0.1, |v| v.parse().unwrap()) };
        while sv.time < t_out - 1e-12 {
            sv.step_to(Some(t_out));
        }
        let p = &sv.particles;
        let vmax = p.vel.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let top = p.pos.iter().map(|x| x.y).fold(0.0, f64::max);
        let f = p.vel.iter().position(|v| v.norm() == vmax).unwrap();
        let nbs = sv.work.neighbours.of(f).len();
        println!(
            "fastest at ({:.4}, {:.4}) v ({:.3e}, {:.3e}) rho {:.1} p {:.1} nb {nbs}",
            p.pos[f].x, p.pos[f].y, p.vel[f].x, p.vel[f].y, p.density[f], p.pressure[f]
        );
        let mean_rho = p.density.iter().sum::<f64>() / p.density.len() as f64;
        println!(
            "t {:.3} steps {} dt {:.2e} div {:?} dens {:?} capped {} vmax {:.2e} top {:.4} mean rho {:.2}",
            sv.time,
            sv.step,
            sv.solves.dt,
            sv.solves.divergence,
            sv.solves.density,
            sv.solves.capped,
            vmax,
            top,
            mean_rho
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
        if x.x > 0.5 {
            v.x = -0.1;
        }
    }
    for _ in 0..30 {
        sv.step();
        let p = &sv.particles;
        let vmax = p.vel.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let rmax = p.density.iter().copied().fold(0.0, f64::max);
        println!(
            "step {} dt {:.1e} div {:?} dens {:?} vmax {:.3} rho max {:.1}",
            sv.step, sv.solves.dt, sv.solves.divergence, sv.solves.density, vmax, rmax
        );
    }
}

#[test]
fn explore_track() {
    let s = tank(0.004);
    let mut sv = solver::<f64>(&s);
    let pts = init::lattice_points(&s);
    let at: Vec<[f64; 2]> = match std::env::var("AT") {
        Ok(v) => v
            .split(';')
            .map(|q| {
                let c: Vec<f64> = q.split(',').map(|x| x.parse().unwrap()).collect();
                [c[0], c[1]]
            })
            .collect(),
        Err(_) => vec![[0.205, 0.005], [0.205, 0.015], [0.205, 0.025], [0.005, 0.005], [0.015, 0.005]],
    };
    let ids: Vec<usize> = at
        .iter()
        .map(|q| {
            let d = |p: &[f64; 3]| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
            (0..pts.len()).min_by(|&a, &b| d(&pts[a]).total_cmp(&d(&pts[b]))).unwrap()
        })
        .collect();
    for _ in 0..std::env::var("N").map_or(8, |v| v.parse().unwrap()) {
        sv.step();
        let p = &sv.particles;
        let mut line = format!("step {} dt {:.1e} it {}:", sv.step, sv.solves.dt, sv.solves.density.iterations);
        for &id in &ids {
            let i = p.id.iter().position(|&x| x as usize == id).unwrap();
            line += &format!(
                " | x {:.5} vx {:+.3} y {:.5} vy {:+.3} rho {:.1} p {:.0} ",
                p.pos[i].x, p.vel[i].x, p.pos[i].y, p.vel[i].y, p.density[i], p.pressure[i]
            );
        }
        println!("{line}");
    }
}

#[test]
fn explore_sink() {
    // A floor particle pushed toward the floor: does its density (fluid + images) rise?
    let s = tank(0.004);
    let mut sv = solver::<f64>(&s);
    sv.step();
    let p = &sv.particles;
    let i = (0..p.pos.len())
        .min_by(|&a, &b| {
            let d = |x: &sphview::sim::real::Vec3<f64>| (x.x - 0.205).powi(2) + (x.y - 0.005).powi(2);
            d(&p.pos[a]).total_cmp(&d(&p.pos[b]))
        })
        .unwrap();
    println!("particle at {:?} density {} nb {}", p.pos[i], p.density[i], sv.work.neighbours.of(i).len());
    let k = &sv.consts;
    for y in [0.005, 0.004, 0.003, 0.002, 0.001] {
        let mut pos = p.pos.clone();
        pos[i].y = y;
        let (mut fluid, mut ghost) = (k.mass * k.kernels.density(0.0), 0.0);
        for x in &pos {
            let d = pos[i] - *x;
            let r2 = d.norm2();
            if r2 > 0.0 && r2 < k.support2 {
                fluid += k.mass * k.kernels.density(r2);
            }
            let m = sphview::sim::real::Vec3::new(x.x, -x.y, 0.0);
            let d = pos[i] - m;
            if d.norm2() < k.support2 {
                ghost += k.mass * k.kernels.density(d.norm2());
            }
        }
        let mut g = sphview::sim::cpu::ghosts::Ghosts::default();
        g.clear();
        let share = g.gather(k, &pos, i, sv.work.neighbours.of(i));
        println!("y {y}: fluid {fluid:.1} images {ghost:.1} total {:.1}; gather {:.1}", fluid + ghost, share.density);
    }
}
