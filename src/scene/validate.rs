//! Scene validation: every value is finite and in range, vectors match the dimension,
//! shapes lie inside the container and hold particles. Errors carry the field's path so
//! the loader can name its line.

use super::{Eos, Scene, Seg, SolverKind, VMax, Viscosity, init};
use crate::number::short;

type Fail = (Vec<Seg>, String);
type Check = Result<(), Fail>;

fn fail(path: &[Seg], message: impl Into<String>) -> Fail {
    (path.to_vec(), message.into())
}

fn join(path: &[Seg], seg: Seg) -> Vec<Seg> {
    let mut p = path.to_vec();
    p.push(seg);
    p
}

use Seg::{Index as I, Key as K};

fn finite(path: &[Seg], v: f64) -> Check {
    if v.is_finite() { Ok(()) } else { Err(fail(path, format!("must be a finite number, got {}", short(v)))) }
}

fn positive(path: &[Seg], v: f64) -> Check {
    finite(path, v)?;
    if v > 0.0 { Ok(()) } else { Err(fail(path, format!("must be > 0, got {}", short(v)))) }
}

fn non_negative(path: &[Seg], v: f64) -> Check {
    finite(path, v)?;
    if v >= 0.0 { Ok(()) } else { Err(fail(path, format!("must be ≥ 0, got {}", short(v)))) }
}

/// lo ≤ v < hi.
fn half_open(path: &[Seg], v: f64, lo: f64, hi: f64) -> Check {
    finite(path, v)?;
    if (lo..hi).contains(&v) {
        Ok(())
    } else {
        Err(fail(path, format!("must be in [{}, {}), got {}", short(lo), short(hi), short(v))))
    }
}

/// A point of the scene's dimension, padded with z = 0 in 2D.
pub(crate) fn point(path: &[Seg], v: &[f64], dim: u32) -> Result<[f64; 3], Fail> {
    if v.len() != dim as usize {
        return Err(fail(path, format!("must have {dim} components (dimension = {dim}), got {}", v.len())));
    }
    for (i, &x) in v.iter().enumerate() {
        finite(&join(path, I(i)), x)?;
    }
    Ok([v[0], v[1], if dim == 3 { v[2] } else { 0.0 }])
}

/// The largest particle count a scene may ask for (memory, not physics, is the limit).
pub const MAX_PARTICLES: u64 = 50_000_000;
/// The most steps a run may be asked for at once (a scene's duration, `--until`,
/// `--at`): 350 times the longest shipped scene (thesis-2d, 1.8e5 steps).
pub const MAX_STEPS: u64 = 100_000_000;
/// The most lattice sites the shapes' own boxes may hold (what filling them costs): a
/// ball fills about half its box, and overlapping shapes each walk their own.
pub const MAX_LATTICE_SITES: u64 = 4 * MAX_PARTICLES;
/// The most grid cells (of side = kernel support) over the container: 2²⁷, half a GiB
/// of cell ranges, well inside u32 indices on the CPU and the GPU.
pub const MAX_CELLS: u64 = 1 << 27;
/// The largest kernel support in lattice spacings: beyond it every particle would
/// neighbour thousands of others (the usual ratio is 2 to 4).
pub const MAX_SUPPORT_SPACINGS: f64 = 16.0;

pub(super) fn validate(s: &Scene) -> Check {
    if s.dimension != 2 && s.dimension != 3 {
        return Err(fail(&[K("dimension")], format!("must be 2 or 3, got {}", s.dimension)));
    }
    let dim = s.dimension;
    positive(&[K("duration")], s.duration)?;
    positive(&[K("dt")], s.dt)?;
    if s.dt > s.duration {
        return Err(fail(&[K("dt")], format!("{} s is longer than the duration {} s", short(s.dt), short(s.duration))));
    }
    let steps = s.duration / s.dt;
    if steps > MAX_STEPS as f64 {
        return Err(fail(
            &[K("duration")],
            format!("{} s is {} steps of dt, over the limit of {MAX_STEPS}", short(s.duration), short(steps)),
        ));
    }
    positive(&[K("output_rate")], s.output_rate)?;
    if let VMax::Limit(v) = s.v_max {
        positive(&[K("v_max")], v)?;
    }

    let c = &s.container;
    let cp = [K("container")];
    let lo = point(&join(&cp, K("min")), &c.min, dim)?;
    let hi = point(&join(&cp, K("max")), &c.max, dim)?;
    for k in 0..dim as usize {
        if hi[k] <= lo[k] {
            return Err(fail(
                &join(&cp, K("max")),
                format!("component {k} ({}) must exceed min's ({})", short(hi[k]), short(lo[k])),
            ));
        }
    }
    non_negative(&join(&cp, K("corner_radius")), c.corner_radius)?;
    let shortest_half = (0..dim as usize).map(|k| 0.5 * (hi[k] - lo[k])).fold(f64::INFINITY, f64::min);
    if c.corner_radius > shortest_half {
        return Err(fail(
            &join(&cp, K("corner_radius")),
            format!("{} exceeds half the shortest side ({})", short(c.corner_radius), short(shortest_half)),
        ));
    }

    let sph = [K("sph")];
    positive(&join(&sph, K("h")), s.sph.h)?;
    let support = s.sph.kernel.support(s.sph.h);
    let cells: f64 = (0..dim as usize).map(|k| ((hi[k] - lo[k]) / support).ceil().max(1.0)).product();
    if cells > MAX_CELLS as f64 {
        return Err(fail(
            &join(&sph, K("h")),
            format!(
                "a kernel support of {} m makes {} grid cells over the container, over the limit of {MAX_CELLS}",
                short(support),
                short(cells)
            ),
        ));
    }
    let eos = join(&sph, K("eos"));
    match (s.sph.solver, &s.sph.eos) {
        (SolverKind::Wcsph, None) => {
            return Err(fail(
                &eos,
                "missing: the WCSPH solver needs an equation of state (or set sph.solver = \"dfsph\")",
            ));
        }
        (SolverKind::Dfsph, Some(_)) => {
            return Err(fail(&eos, "DFSPH has no equation of state (its pressure comes from the solves): remove it"));
        }
        (_, Some(Eos::Linear { k })) => positive(&join(&eos, K("k")), *k)?,
        (_, Some(Eos::Tait { b, gamma })) => {
            let (b, gamma) = (*b, *gamma);
            positive(&join(&eos, K("b")), b)?;
            finite(&join(&eos, K("gamma")), gamma)?;
            if gamma < 1.0 {
                return Err(fail(&join(&eos, K("gamma")), format!("must be ≥ 1, got {}", short(gamma))));
            }
        }
        (SolverKind::Dfsph, None) => {}
    }
    validate_dfsph(s, &sph)?;
    let visc = join(&sph, K("viscosity"));
    match s.sph.viscosity {
        Viscosity::Laplacian { mu } => non_negative(&join(&visc, K("mu")), mu)?,
        Viscosity::Monaghan { .. } if s.sph.solver == SolverKind::Dfsph => {
            return Err(fail(
                &visc,
                "DFSPH takes kind = \"laplacian\" (Monaghan's artificial viscosity needs a speed of sound)",
            ));
        }
        Viscosity::Monaghan { alpha, beta, eta2 } => {
            non_negative(&join(&visc, K("alpha")), alpha)?;
            non_negative(&join(&visc, K("beta")), beta)?;
            positive(&join(&visc, K("eta2")), eta2)?;
        }
    }

    positive(&[K("wall"), K("stiffness")], s.wall.stiffness)?;
    half_open(&[K("wall"), K("damping_ratio")], s.wall.damping_ratio, 0.0, 1.0)?;

    validate_timeline(s, dim)?;
    validate_fluid(s, dim, (lo, hi))
}

fn validate_dfsph(s: &Scene, sph: &[Seg]) -> Check {
    let path = join(sph, K("dfsph"));
    let Some(d) = &s.sph.dfsph else { return Ok(()) };
    if s.sph.solver != SolverKind::Dfsph {
        return Err(fail(&path, "only with sph.solver = \"dfsph\""));
    }
    for (key, v) in [("density_error", d.density_error), ("divergence_error", d.divergence_error)] {
        half_open(&join(&path, K(key)), v, 1e-9, 0.5)?;
    }
    if !(1..=10_000).contains(&d.max_iterations) {
        return Err(fail(&join(&path, K("max_iterations")), format!("must be in 1 … 10000, got {}", d.max_iterations)));
    }
    half_open(&join(&path, K("cfl")), d.cfl, 1e-3, 1.0)?;
    let omega = join(&path, K("relaxation"));
    finite(&omega, d.relaxation)?;
    if !(0.05..=1.0).contains(&d.relaxation) {
        return Err(fail(&omega, format!("must be in [0.05, 1], got {}", short(d.relaxation))));
    }
    if let Some(dt_min) = d.dt_min {
        positive(&join(&path, K("dt_min")), dt_min)?;
        if dt_min > s.dt {
            return Err(fail(
                &join(&path, K("dt_min")),
                format!("{} s exceeds the largest step dt = {} s", short(dt_min), short(s.dt)),
            ));
        }
    }
    Ok(())
}

fn keyframes(path: &[Seg], frames: &[Vec<f64>], what: &str) -> Check {
    if frames.is_empty() {
        return Err(fail(path, format!("needs at least one [time, {what}] keyframe")));
    }
    let mut last = f64::NEG_INFINITY;
    for (i, frame) in frames.iter().enumerate() {
        let p = join(path, I(i));
        let &[t, v] = frame.as_slice() else {
            return Err(fail(&p, format!("must be [time, {what}], 2 numbers, got {}", frame.len())));
        };
        finite(&p, t)?;
        finite(&p, v)?;
        if t < last {
            return Err(fail(
                &p,
                format!("keyframe time {} comes before the previous one ({})", short(t), short(last)),
            ));
        }
        last = t;
    }
    Ok(())
}

fn validate_timeline(s: &Scene, dim: u32) -> Check {
    let tl = [K("timeline")];
    keyframes(&join(&tl, K("gravity")), &s.timeline.gravity, "m/s²")?;
    keyframes(&join(&tl, K("box_angle")), &s.timeline.box_angle, "degrees")?;
    for (i, cf) in s.timeline.central_force.iter().enumerate() {
        let p = join(&join(&tl, K("central_force")), I(i));
        finite(&join(&p, K("start")), cf.start)?;
        finite(&join(&p, K("end")), cf.end)?;
        if cf.end <= cf.start {
            return Err(fail(
                &join(&p, K("end")),
                format!("{} must be after start ({})", short(cf.end), short(cf.start)),
            ));
        }
        finite(&join(&p, K("force")), cf.force)?;
        positive(&join(&p, K("radius")), cf.radius)?;
        point(&join(&p, K("centre")), &cf.centre, dim)?;
        half_open(&join(&p, K("friction")), cf.friction, 0.0, 1.0)?;
    }
    Ok(())
}

fn validate_fluid(s: &Scene, dim: u32, (cmin, cmax): ([f64; 3], [f64; 3])) -> Check {
    let f = &s.fluid;
    let fp = [K("fluid")];
    positive(&join(&fp, K("spacing")), f.spacing)?;
    let support = s.sph.kernel.support(s.sph.h);
    if support > MAX_SUPPORT_SPACINGS * f.spacing {
        return Err(fail(
            &join(&fp, K("spacing")),
            format!(
                "the kernel support ({} m) spans more than {MAX_SUPPORT_SPACINGS} spacings ({} m): choose h ≈ 2–4 spacings",
                short(support),
                short(f.spacing)
            ),
        ));
    }
    half_open(&join(&fp, K("jitter")), f.jitter, 0.0, 0.5)?;
    if let Some(m) = f.particle_mass {
        positive(&join(&fp, K("particle_mass")), m)?;
    }
    if let Some(rho) = f.rest_density {
        positive(&join(&fp, K("rest_density")), rho)?;
    }
    if f.particle_mass.is_none() && f.rest_density.is_none() {
        return Err(fail(&fp, "give particle_mass or rest_density (or both)"));
    }
    if f.ball.is_empty() && f.block.is_empty() {
        return Err(fail(&fp, "no particles: add a [[fluid.ball]] or [[fluid.block]]"));
    }
    // Shapes must fit the container's bounding box; the lattice filter then leaves out
    // points in the rounded edges and corners (a dam-break column may touch the walls).
    let within = |lo: [f64; 3], hi: [f64; 3]| (0..dim as usize).all(|k| lo[k] >= cmin[k] && hi[k] <= cmax[k]);
    for (i, b) in f.ball.iter().enumerate() {
        let p = join(&join(&fp, K("ball")), I(i));
        let c = point(&join(&p, K("centre")), &b.centre, dim)?;
        positive(&join(&p, K("radius")), b.radius)?;
        if let Some(v) = &b.velocity {
            point(&join(&p, K("velocity")), v, dim)?;
        }
        if !within(c.map(|x| x - b.radius), c.map(|x| x + b.radius)) {
            return Err(fail(&p, "the ball reaches outside the container"));
        }
    }
    for (i, b) in f.block.iter().enumerate() {
        let p = join(&join(&fp, K("block")), I(i));
        let lo = point(&join(&p, K("min")), &b.min, dim)?;
        let hi = point(&join(&p, K("max")), &b.max, dim)?;
        if let Some(v) = &b.velocity {
            point(&join(&p, K("velocity")), v, dim)?;
        }
        for k in 0..dim as usize {
            if hi[k] <= lo[k] {
                return Err(fail(
                    &join(&p, K("max")),
                    format!("component {k} ({}) must exceed min's ({})", short(hi[k]), short(lo[k])),
                ));
            }
        }
        if !within(lo, hi) {
            return Err(fail(&p, "the block reaches outside the container"));
        }
    }
    // Filling costs the shapes' own sites; they are bounded before any is visited, and
    // the count (each site once, however many shapes hold it) stops at the limit.
    let sites = init::lattice_bound(s);
    if sites > MAX_LATTICE_SITES {
        return Err(fail(
            &join(&fp, K("spacing")),
            format!("the shapes' boxes hold {sites} lattice sites, over the limit of {MAX_LATTICE_SITES}"),
        ));
    }
    match init::count_up_to(s, MAX_PARTICLES) {
        0 => Err(fail(&fp, "no particles: the shapes hold no lattice point at this spacing")),
        n if n > MAX_PARTICLES => {
            Err(fail(&join(&fp, K("spacing")), format!("makes more than {MAX_PARTICLES} particles, the limit")))
        }
        _ => Ok(()),
    }
}
