//! Stability on stiff and extreme cases: a matrix of variations of one base scene (a
//! block of water collapsing in a closed box), each run until it ends or fails. A case
//! is unstable at the first step that breaks the health check that stops `sphview run`
//! (src/sim/health/, docs/health.md): a non-finite value, a particle outside, a speed
//! or kinetic energy beyond the scene's bounds. Beside that the study flags, without
//! stopping, the first step that stops making physical sense: a density beyond
//! `MAX_DENSITY_RATIO` ρ0, or growth of the total energy — kinetic, potential and the
//! equation of state's internal energy — beyond `ENERGY_GROWTH` of the energy available
//! after the first step (the box is closed and still, so the fluid can only lose energy;
//! counting the internal energy keeps a compressed start, such as coincident particles,
//! from reading as a gain). The DFSPH cases run the base's DFSPH twin (its internal
//! energy is zero: DFSPH has no equation of state).

use super::{StudyError, vary};
use crate::drive::{Choice, DriveError, Engine, Initial, Started, start_from};
use crate::gpu::Context;
use crate::scene::init;
use crate::scene::{Ball, Dfsph, Eos, NegativePressure, Scene, VMax, Viscosity};
use crate::sim::diagnostics::Diagnostics;
use crate::sim::health::energy::internal_energy;
use crate::sim::limits;
use crate::sim::params::Params;
use std::ops::ControlFlow;
use std::sync::Arc;
use web_time::Instant;

/// The base scene of the matrix.
pub const BASE: &str = include_str!("scenes/stability-base.toml");
pub const MAX_DENSITY_RATIO: f64 = 3.0;
/// The health check's `energy` rule's share, which the study flags without stopping.
pub use crate::sim::health::rules::ENERGY_GROWTH;

/// One case: a scene, optionally with its own initial particles.
#[derive(Clone, Debug)]
pub struct Case {
    pub group: &'static str,
    pub label: String,
    pub scene: Scene,
    /// Particles in place of the scene's lattice (at rest).
    pub points: Option<Vec<[f64; 3]>>,
    pub engine: Engine,
    /// Simulated time to run to, s (the scene's end unless capped).
    pub until: f64,
}

/// How a case ended.
#[derive(Clone, Debug)]
pub struct Verdict {
    pub group: &'static str,
    pub label: String,
    pub particles: usize,
    pub steps: u64,
    /// The simulated time reached, s.
    pub time: f64,
    /// The first step the health check stops, its time and why; `None` when stable.
    pub failure: Option<(u64, f64, String)>,
    /// The first step that breaks physical sense (the run goes on), its time and why.
    pub nonphysical: Option<(u64, f64, String)>,
    /// The largest max(ρ/ρ0 − 1, 0) of the run.
    pub max_compression: f64,
    pub max_speed: f64,
    /// (E_end − E_start) / E_available.
    pub energy_drift: f64,
    pub wall_s: f64,
}

impl Verdict {
    pub fn stable(&self) -> bool {
        self.failure.is_none()
    }
}

/// The base scene.
pub fn base() -> Scene {
    Scene::parse(BASE, "<stability base>").expect("the stability base scene is valid")
}

fn variant(base: &Scene, what: &str, change: impl FnOnce(&mut Scene)) -> Result<Scene, StudyError> {
    let mut s = base.clone();
    change(&mut s);
    Ok(s.validated(&format!("stability: {what}"))?)
}

/// The matrix. `large` adds a million-particle GPU case (a few steps).
pub fn matrix(large: bool, gpu: bool) -> Result<Vec<Case>, StudyError> {
    let b = base();
    let p = Params::new(&b);
    let mut out = Vec::new();
    let mut push = |group, label: String, scene: Scene, points| {
        let until = Params::new(&scene).end_time(scene.duration);
        out.push(Case { group, label, scene, points, engine: Engine::CpuF32, until });
    };
    for k in [5e3, 5e5, 5e7, 5e9] {
        push("wall K", format!("K = {k:.0e}"), variant(&b, "wall K", |s| s.wall.stiffness = k)?, None);
    }
    for f in [1.0, 10.0, 100.0, 1000.0] {
        let s = variant(&b, "eos", |s| {
            s.sph.eos = s.sph.eos.as_ref().map(|e| match *e {
                Eos::Linear { k } => Eos::Linear { k: k * f },
                Eos::Tait { b, gamma } => Eos::Tait { b: b * f, gamma },
            })
        })?;
        push("EOS stiffness", format!("× {f}"), s, None);
    }
    let keep = variant(&b, "negative pressure kept", |s| s.sph.negative_pressure = NegativePressure::Keep)?;
    push("EOS stiffness", "× 1, negative p kept".into(), keep, None);
    let limit = limits::dt_limit(&p);
    for f in [0.25, 1.0, 4.0, 16.0] {
        push("dt / limit", format!("× {f}"), variant(&b, "dt", |s| s.dt = f * limit)?, None);
    }
    for f in [1.0, 4.0, 16.0, 64.0, 256.0] {
        let s = variant(&b, "inviscid", |s| {
            s.sph.viscosity = Viscosity::Laplacian { mu: 0.0 };
            s.v_max = VMax::Off;
            s.dt = f * limit;
        })?;
        push("inviscid, no v_max", format!("dt × {f} limit"), s, None);
    }
    push("v_max", "on (10 m/s)".into(), b.clone(), None);
    push("v_max", "off".into(), variant(&b, "v_max", |s| s.v_max = VMax::Off)?, None);
    let stiff = |s: &mut Scene| {
        s.v_max = VMax::Off;
        if let Some(Eos::Tait { b, .. }) = &mut s.sph.eos {
            *b *= 1000.0;
        }
    };
    push("v_max", "off, EOS × 1000".into(), variant(&b, "v_max off, stiff", stiff)?, None);
    push(
        "v_max",
        "off, dt × 16 limit".into(),
        variant(&b, "v_max off, dt", |s| {
            s.v_max = VMax::Off;
            s.dt = 16.0 * limit;
        })?,
        None,
    );
    let lattice = init::lattice_points(&b);
    let doubled: Vec<[f64; 3]> = lattice.iter().flat_map(|&q| [q, q]).collect();
    push("start", "coincident pairs".into(), b.clone(), Some(doubled.clone()));
    let cell = p.support;
    let one_cell: Vec<[f64; 3]> = (0..64)
        .map(|i| {
            let f = |k: u32| ((i >> (2 * k)) & 3) as f64 / 4.0 + 0.125;
            [0.5 + cell * (f(0) - 0.5), 0.5 + cell * (f(1) - 0.5), 0.5 + cell * (f(2) - 0.5)]
        })
        .collect();
    push("start", "64 in one cell".into(), b.clone(), Some(one_cell.clone()));
    let jet = |v: [f64; 3]| {
        move |s: &mut Scene| {
            s.v_max = VMax::Off;
            s.fluid.block.clear();
            s.fluid.ball = vec![Ball { centre: vec![0.5, 0.5, 0.5], radius: 0.12, velocity: Some(v.to_vec()) }];
        }
    };
    let c = 50.0 / 3f64.sqrt();
    let e = 50.0 / 2f64.sqrt();
    push("jet 50 m/s", "into a corner".into(), variant(&b, "jet", jet([c, c, c]))?, None);
    push("jet 50 m/s", "into an edge".into(), variant(&b, "jet", jet([e, e, 0.0]))?, None);
    push("container", "corner radius 0".into(), variant(&b, "r = 0", |s| s.container.corner_radius = 0.0)?, None);
    push("container", "sphere (r = ½ side)".into(), variant(&b, "sphere", |s| s.container.corner_radius = 0.5)?, None);
    let thin = variant(&b, "thin box", |s| {
        s.container.max = vec![1.0, 1.0, 0.06];
        s.container.corner_radius = 0.02;
        s.fluid.block[0].min = vec![0.3, 0.3, 0.0];
        s.fluid.block[0].max = vec![0.7, 0.7, 0.06];
    })?;
    push("container", "thin box (6 cm)".into(), thin, None);
    let one = variant(&b, "one particle", |s| {
        s.fluid.block.clear();
        s.fluid.ball = vec![Ball { centre: vec![0.5, 0.5, 0.5], radius: 0.01, velocity: None }];
    })?;
    push("count", "one particle".into(), one, None);
    dfsph(&b, &mut push)?;
    let twin = vary::with_dfsph(&b, 1e-3)?;
    push("DFSPH extreme", "coincident pairs".into(), twin.clone(), Some(doubled));
    push("DFSPH extreme", "64 in one cell".into(), twin.clone(), Some(one_cell));
    push("DFSPH extreme", "jet 50 m/s, corner".into(), variant(&twin, "dfsph jet", jet([c, c, c]))?, None);
    if large && gpu {
        let big = variant(&b, "1M particles", |s| {
            s.fluid.spacing = 0.004;
            s.sph.h = 0.01;
            s.dt = 0.25 * limit / 10.0;
        })?;
        // Five steps of the GPU's fixed dt.
        let until = 5.0 * big.dt;
        out.push(Case {
            group: "count",
            label: "1M (gpu, 5 steps)".into(),
            scene: big,
            points: None,
            engine: Engine::Gpu,
            until,
        });
    }
    Ok(out)
}

/// The DFSPH cases: the base's DFSPH twin (`vary::with_dfsph`) with its CFL number λ
/// free (dt ≤ 20 ms, so the CFL rule alone sets the step), its largest step × 1 … 16,
/// its tolerance 1e-2 … 1e-4, plain Jacobi (ω = 1), which docs/model.md says diverges on
/// a lattice's shortest waves; and all without viscosity at dt ≤ 20 ms.
fn dfsph(
    b: &Scene,
    push: &mut impl FnMut(&'static str, String, Scene, Option<Vec<[f64; 3]>>),
) -> Result<(), StudyError> {
    let twin = vary::with_dfsph(b, 1e-3)?;
    let with = |what: &str, change: &dyn Fn(&mut Dfsph, &mut f64)| {
        variant(&twin, what, |s| {
            if let Some(d) = s.sph.dfsph.as_mut() {
                change(d, &mut s.dt);
            }
        })
    };
    for cfl in [0.4, 0.7, 0.95] {
        let s = with("dfsph cfl", &|d, dt| (d.cfl, *dt) = (cfl, 0.02))?;
        push("DFSPH λ", format!("λ = {cfl}, dt ≤ 20 ms"), s, None);
    }
    for f in [1.0, 4.0, 16.0] {
        let s = with("dfsph dt", &|_, dt| *dt *= f)?;
        push("DFSPH dt max", format!("× {f} ({:.1} ms)", 1e3 * f * twin.dt), s, None);
    }
    for tol in [1e-2, 1e-3, 1e-4] {
        let s = with("dfsph tolerance", &|d, _| (d.density_error, d.divergence_error) = (tol, tol))?;
        push("DFSPH tolerance", format!("{tol:.0e}"), s, None);
    }
    push("DFSPH tolerance", "1e-3, ω = 1 (Jacobi)".into(), with("dfsph jacobi", &|d, _| d.relaxation = 1.0)?, None);
    let inviscid = |what: &str, change: &dyn Fn(&mut Dfsph)| {
        variant(&twin, what, |s| {
            s.sph.viscosity = Viscosity::Laplacian { mu: 0.0 };
            s.dt = 0.02;
            if let Some(d) = s.sph.dfsph.as_mut() {
                change(d);
            }
        })
    };
    push("DFSPH inviscid", "λ = 0.4".into(), inviscid("dfsph inviscid", &|_| {})?, None);
    push("DFSPH inviscid", "λ = 0.95".into(), inviscid("dfsph inviscid", &|d| d.cfl = 0.95)?, None);
    let jacobi = inviscid("dfsph inviscid jacobi", &|d| (d.cfl, d.relaxation) = (0.95, 1.0))?;
    push("DFSPH inviscid", "λ = 0.95, ω = 1".into(), jacobi, None);
    let capped = inviscid("dfsph inviscid capped", &|d| (d.cfl, d.max_iterations) = (0.95, 2))?;
    push("DFSPH inviscid", "λ = 0.95, ≤ 2 iterations".into(), capped, None);
    Ok(())
}

/// The first rule of physical sense a state breaks, if any; `energy` is KE + PE + U.
fn nonphysical(energy: f64, compression: f64, e0: f64, available: f64) -> Option<String> {
    if compression + 1.0 > MAX_DENSITY_RATIO {
        return Some(format!("density {:.2} ρ0 beyond {MAX_DENSITY_RATIO} ρ0", compression + 1.0));
    }
    let growth = (energy - e0) / available;
    if growth > ENERGY_GROWTH {
        return Some(format!("energy grew by {:.1} % of the available", 100.0 * growth));
    }
    None
}

/// Runs one case, checking every step.
pub fn run_case(case: &Case, ctx: Option<&Arc<Context>>) -> Result<Verdict, StudyError> {
    let initial = match &case.points {
        Some(points) => Initial { points: points.clone(), velocities: vec![[0.0; 3]; points.len()] },
        None => Initial::of(&case.scene),
    };
    let err = |e: DriveError| StudyError::Run { case: case.label.clone(), message: e.to_string() };
    let points = initial.points.clone();
    let Started { mut solver, params, health, .. } =
        start_from(&case.scene, initial, Choice::Only(case.engine), ctx).map_err(err)?;
    let err = |e: crate::sim::solver::SolverError| err(e.into());
    let d0 = solver.diagnostics().map_err(err)?;
    // Total energy and the largest compression max(ρ/ρ0 − 1, 0) of a state.
    let energy = |s: &mut dyn crate::sim::solver::Solver, d: &Diagnostics| -> Result<(f64, f64), StudyError> {
        let st = s.state().map_err(err)?;
        let compression = st.density.iter().map(|&r| f64::from(r) / params.rest_density - 1.0).fold(0.0, f64::max);
        Ok((d.kinetic_energy + d.potential_energy + internal_energy(&params, &st.density), compression))
    };
    let g = params.timeline.at(0.0).gravity;
    let g_len = g.iter().map(|x| x * x).sum::<f64>().sqrt();
    let floor = params.container.centre.to_f64()[1] - params.container.half.to_f64()[1];
    let lift = params.mass * g_len * points.iter().map(|q| q[1] - floor).sum::<f64>();
    let (mut e0, mut available) = (0.0, 1.0);
    let mut o = Verdict {
        group: case.group,
        label: case.label.clone(),
        particles: points.len(),
        steps: 0,
        time: 0.0,
        failure: None,
        nonphysical: None,
        max_compression: 0.0,
        max_speed: d0.max_speed,
        energy_drift: 0.0,
        wall_s: 0.0,
    };
    let start = Instant::now();
    // One step at a time, each checked, to the case's end.
    while solver.time() < case.until - 1e-9 {
        solver.advance(1).map_err(err)?;
        let step = solver.steps();
        (o.steps, o.time) = (step, solver.time());
        // The bounds that stop `sphview run` (src/sim/health/), checked every step; its
        // physics rules are left out: the study flags nonphysical states its own way.
        if let Err(e) = health.check(&solver.health().map_err(err)?) {
            o.failure = Some((step, solver.time(), e.to_string()));
            break;
        }
        let d = solver.diagnostics().map_err(err)?;
        o.max_speed = o.max_speed.max(d.max_speed);
        let (e, compression) = energy(solver.as_mut(), &d)?;
        o.max_compression = o.max_compression.max(compression);
        if step == 1 {
            // The first density pass gives the internal energy of the start.
            e0 = e;
            available = (e - d.potential_energy + lift).max(1e-12);
        }
        o.energy_drift = (e - e0) / available;
        if o.nonphysical.is_none()
            && let Some(why) = nonphysical(e, compression, e0, available)
        {
            o.nonphysical = Some((step, solver.time(), why));
        }
    }
    o.wall_s = start.elapsed().as_secs_f64();
    Ok(o)
}

/// Runs the matrix, calling `progress` after each case.
pub fn run(
    cases: &[Case],
    ctx: Option<&Arc<Context>>,
    progress: &mut dyn FnMut(&Verdict) -> ControlFlow<()>,
) -> Result<Vec<Verdict>, StudyError> {
    let mut out = Vec::new();
    for c in cases {
        let o = run_case(c, ctx)?;
        let flow = progress(&o);
        out.push(o);
        if flow.is_break() {
            break;
        }
    }
    Ok(out)
}

/// The outcomes as a markdown table.
pub fn markdown(rows: &[Verdict]) -> String {
    let mut s = String::from(
        "| group | case | particles | steps | result | max compression | max speed m/s | energy drift | wall s |\n\
         |---|---|---:|---:|---|---:|---:|---:|---:|\n",
    );
    for o in rows {
        let result = match (&o.failure, &o.nonphysical) {
            (Some((step, t, why)), _) => format!("**unstable** at step {step} (t = {t:.4} s): {why}"),
            (None, Some((step, t, why))) => format!("stable, nonphysical from step {step} (t = {t:.4} s): {why}"),
            (None, None) => "stable".to_string(),
        };
        s.push_str(&format!(
            "| {} | {} | {} | {} | {result} | {:.3} | {:.3} | {:+.2e} | {:.2} |\n",
            o.group, o.label, o.particles, o.steps, o.max_compression, o.max_speed, o.energy_drift, o.wall_s
        ));
    }
    s
}

/// The outcomes as CSV.
pub fn csv(rows: &[Verdict]) -> String {
    let mut s = String::from(
        "group,case,particles,steps,stable,fail_step,fail_time,reason,nonphysical_step,nonphysical_reason,\
         max_compression,max_speed,energy_drift,wall_s\n",
    );
    for o in rows {
        let (fs, ft, why) = match &o.failure {
            Some((a, b, c)) => (a.to_string(), format!("{b:e}"), c.clone()),
            None => (String::new(), String::new(), String::new()),
        };
        let (ns, nwhy) = match &o.nonphysical {
            Some((a, _, c)) => (a.to_string(), c.clone()),
            None => (String::new(), String::new()),
        };
        s.push_str(&format!(
            "{},\"{}\",{},{},{},{fs},{ft},\"{why}\",{ns},\"{nwhy}\",{:e},{:e},{:e},{:.4}\n",
            o.group,
            o.label,
            o.particles,
            o.steps,
            o.stable(),
            o.max_compression,
            o.max_speed,
            o.energy_drift,
            o.wall_s
        ));
    }
    s
}
