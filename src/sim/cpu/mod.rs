//! The CPU reference solver: the same stages the GPU runs, in the same order, with the
//! same names — `grid`, `density`, `forces`, `integrate` (which collides) — generic over
//! `f32` and `f64`, multithreaded with rayon and deterministic: every particle's sums
//! run over its neighbours in one fixed order, so 1 or N threads give the same bits.

pub mod advect;
pub mod density;
pub mod dfsph;
pub mod forces;
pub mod ghosts;
pub mod grid;
pub mod integrate;
pub mod simd;

use crate::scene;
use crate::sim::container::{RoundedBox, WallResponse};
use crate::sim::health::log::HealthLog;
use crate::sim::health::{Sample, Summary};
use crate::sim::kernels::{Kernels, lattice_neighbours};
use crate::sim::params::Params;
use crate::sim::plan::{Plan, Stage};
use crate::sim::real::{Real, Vec3};
use crate::sim::state::State;
use crate::sim::timeline::Environment;
use crate::sim::wall::WallTable;
use grid::Grid;
use simd::Isa;

/// Equation of state in precision R.
#[derive(Clone, Copy, Debug)]
pub enum CpuEos<R> {
    Linear { k: R },
    Tait { b: R, gamma: R },
}

/// Viscosity model in precision R; `eta2` is η² = eta2 · h² already multiplied out.
#[derive(Clone, Copy, Debug)]
pub enum Visc<R> {
    Laplacian { mu: R },
    Monaghan { alpha: R, beta: R, eta2: R },
}

/// The per-step constants of every stage, in precision R.
#[derive(Clone, Debug)]
pub struct Consts<R> {
    pub kernels: Kernels<R>,
    pub support2: R,
    pub mass: R,
    pub rest_density: R,
    pub speed_of_sound: R,
    /// `None` with DFSPH, whose pressure comes from its solves.
    pub eos: Option<CpuEos<R>>,
    /// Set negative pressures to zero.
    pub clamp_negative: bool,
    pub visc: Visc<R>,
    /// The symmetric pressure force (else Müller's; docs/model.md, pressure force).
    pub symmetric: bool,
    /// Present when the walls count in the density of a WCSPH scene (docs/model.md,
    /// walls).
    pub wall_table: Option<WallTable<R>>,
    /// DFSPH with walls that count: the walls are the fluid's mirror images.
    pub ghost_walls: bool,
    pub dt: R,
    pub v_max: Option<R>,
    pub container: RoundedBox<R>,
    pub wall: WallResponse<R>,
    /// Present for DFSPH scenes.
    pub dfsph: Option<dfsph::DfsphConsts<R>>,
}

impl<R: Real> Consts<R> {
    pub fn new(p: &Params) -> Self {
        let kernels = Kernels::new(p.kernel, p.dim, p.h);
        Self {
            kernels,
            support2: R::c(p.support * p.support),
            mass: R::c(p.mass),
            rest_density: R::c(p.rest_density),
            speed_of_sound: R::c(p.speed_of_sound),
            eos: p.eos.as_ref().map(|e| match *e {
                scene::Eos::Linear { k } => CpuEos::Linear { k: R::c(k) },
                scene::Eos::Tait { b, gamma } => CpuEos::Tait { b: R::c(b), gamma: R::c(gamma) },
            }),
            clamp_negative: p.negative_pressure == scene::NegativePressure::Clamp,
            visc: match p.viscosity {
                scene::Viscosity::Laplacian { mu } => Visc::Laplacian { mu: R::c(mu) },
                scene::Viscosity::Monaghan { alpha, beta, eta2 } => {
                    Visc::Monaghan { alpha: R::c(alpha), beta: R::c(beta), eta2: R::c(eta2 * p.h * p.h) }
                }
            },
            symmetric: p.pressure_force == scene::PressureForce::Symmetric,
            wall_table: (p.wall_density && p.dfsph.is_none()).then(|| WallTable::of(p).cast()),
            ghost_walls: p.wall_density && p.dfsph.is_some(),
            dt: R::c(p.dt),
            v_max: p.v_max.map(R::c),
            container: p.container.cast(),
            wall: WallResponse { factor: R::c(p.wall_factor) },
            dfsph: p.dfsph.as_ref().map(|d| dfsph::DfsphConsts {
                density_error: R::c(d.density_error),
                divergence_error: R::c(d.divergence_error),
                max_iterations: d.max_iterations,
                relaxation: R::c(d.relaxation),
                cfl: d.cfl,
                dt_min: d.dt_min.unwrap_or(p.dt),
                dt_max: p.dt,
                spacing: p.spacing,
                min_neighbours: (0.6 * lattice_neighbours(&kernels, p.spacing) as f64).ceil() as usize,
                eps: R::c(1e-9 * (p.rest_density / p.h).powi(2)),
            }),
        }
    }
}

/// Particle arrays, kept in cell order after each `grid` stage; `id` maps back.
#[derive(Clone, Debug, Default)]
pub struct Particles<R> {
    pub pos: Vec<Vec3<R>>,
    /// Half-step velocities v(t − dt/2) (v(0) before the first step).
    pub vel: Vec<Vec3<R>>,
    pub density: Vec<R>,
    pub pressure: Vec<R>,
    pub accel: Vec<Vec3<R>>,
    pub id: Vec<u32>,
    /// DFSPH: the stiffness each solve applied last step, [density, divergence] (the
    /// next step's warm start); empty for WCSPH.
    pub warm: Vec<[R; 2]>,
}

impl<R: Real> Particles<R> {
    pub fn new(points: &[[f64; 3]]) -> Self {
        let n = points.len();
        Self {
            pos: points.iter().map(|&p| Vec3::from_f64(p)).collect(),
            vel: vec![Vec3::zero(); n],
            density: vec![R::zero(); n],
            pressure: vec![R::zero(); n],
            accel: vec![Vec3::zero(); n],
            id: (0..n as u32).collect(),
            warm: Vec::new(),
        }
    }
}

/// Buffers the stages keep from step to step, so that a step allocates nothing.
#[derive(Clone, Debug, Default)]
pub struct Workspace<R> {
    pub sort: grid::SortBuffers<R>,
    pub axes: density::Axes<R>,
    /// Recorded by `density`, walked by `forces`.
    pub neighbours: density::Neighbours,
    pub forces: forces::Packing<R>,
    pub dfsph: dfsph::Work<R>,
    /// The stiffness of one solve, unpacked from `Particles::warm`.
    pub kappa: Vec<R>,
}

/// The CPU solver: parameters, constants, the particles and the grid.
pub struct CpuSolver<R> {
    pub params: Params,
    pub consts: Consts<R>,
    pub particles: Particles<R>,
    /// Cells of half the support ([`Grid::fine`]), not the GPU's.
    pub grid: Grid,
    pub work: Workspace<R>,
    /// The instruction set of the hot loops (AVX2 where the CPU has it).
    pub isa: Isa,
    /// The stages a step runs, in order (the GPU encodes the same plan).
    pub plan: Plan,
    /// Simulated time, s.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// DFSPH: how the last step went, and the capped solves so far.
    pub solves: Solves,
    /// The health summary of every step since the last check (docs/health.md).
    pub log: HealthLog,
}

/// DFSPH's last step: its dt and both solves; with the count of solves so far that
/// reached the iteration cap above tolerance, and the run's totals.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Solves {
    pub dt: f64,
    pub divergence: dfsph::Solve,
    pub density: dfsph::Solve,
    pub capped: u64,
    pub totals: Totals,
}

/// A DFSPH run so far: steps, their dt and both solves' iterations.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Totals {
    pub steps: u64,
    pub dt_min: f64,
    pub dt_max: f64,
    /// Σ iterations and the most in one step: [divergence, density].
    pub iterations: [u64; 2],
    pub most: [u32; 2],
}

impl Totals {
    pub fn add(&mut self, dt: f64, divergence: &dfsph::Solve, density: &dfsph::Solve) {
        self.dt_min = if self.steps == 0 { dt } else { self.dt_min.min(dt) };
        self.dt_max = self.dt_max.max(dt);
        self.steps += 1;
        for (k, s) in [divergence, density].into_iter().enumerate() {
            self.iterations[k] += u64::from(s.iterations);
            self.most[k] = self.most[k].max(s.iterations);
        }
    }

    /// The run in words, for `run`'s summary (nothing before the first step).
    pub fn describe(&self, capped: u64) -> Vec<String> {
        if self.steps == 0 {
            return Vec::new();
        }
        let mean = |k: usize| self.iterations[k] as f64 / self.steps as f64;
        vec![
            format!("dfsph      dt from {:.3e} to {:.3e} s", self.dt_min, self.dt_max),
            format!(
                "           iterations per step: density mean {:.2}, most {}; divergence mean {:.2}, most {}; \
                 {capped} solves at the cap",
                mean(1),
                self.most[1],
                mean(0),
                self.most[0]
            ),
        ]
    }
}

impl<R: Real> CpuSolver<R> {
    pub fn new(params: Params, points: &[[f64; 3]]) -> Self {
        let consts = Consts::new(&params);
        let grid = Grid::fine(&params);
        let plan = Plan::of(&params);
        let mut particles = Particles::new(points);
        if params.dfsph.is_some() {
            particles.warm = vec![[R::zero(); 2]; points.len()];
        }
        Self {
            consts,
            grid,
            plan,
            particles,
            params,
            work: Workspace::default(),
            isa: Isa::detect(),
            time: 0.0,
            step: 0,
            solves: Solves::default(),
            log: HealthLog::default(),
        }
    }

    /// The timeline's values at the current time.
    pub fn environment(&self) -> Environment {
        self.params.timeline.at(self.time)
    }

    /// One time step: the plan's stages in order.
    pub fn step(&mut self) {
        self.step_to(None);
    }

    /// One time step; a DFSPH step is shortened to land on `until` when it is near, and
    /// on the timeline's next keyframe (`Schedule::next_change`) before it.
    pub fn step_to(&mut self, until: Option<f64>) {
        let env = self.environment();
        // Only an incompressible step's length varies (a WCSPH step is the scene's dt).
        let change = self.consts.dfsph.as_ref().and_then(|_| self.params.timeline.next_change(self.time));
        let until = match (until, change) {
            (Some(t), Some(c)) => Some(t.min(c)),
            (t, c) => t.or(c),
        };
        let mut dt = self.params.dt;
        let (p, w, k, isa) = (&mut self.particles, &mut self.work, &self.consts, self.isa);
        for pass in &self.plan.passes {
            match pass.stage {
                Stage::Grid => grid::build_with(&mut self.grid, p, &mut w.sort),
                // The density stage records the neighbour lists the forces stage reuses.
                Stage::Density => {
                    density::compute_into(density::Io {
                        grid: &self.grid,
                        pos: &p.pos,
                        k,
                        density: &mut p.density,
                        pressure: &mut p.pressure,
                        axes: &mut w.axes,
                        nb: &mut w.neighbours,
                        isa,
                    });
                }
                Stage::Forces => {
                    let inputs =
                        forces::Inputs { pos: &p.pos, vel: &p.vel, density: &p.density, pressure: &p.pressure };
                    forces::compute_into(forces::Io {
                        nb: &w.neighbours,
                        inputs: &inputs,
                        k,
                        env: &env,
                        accel: &mut p.accel,
                        packing: &mut w.forces,
                        isa,
                    });
                    if k.ghost_walls {
                        dfsph::wall_viscosity(k, &p.vel, &p.density, &w.dfsph, &mut p.accel);
                    }
                }
                Stage::Factor => dfsph::factor(dfsph::FactorIo {
                    nb: &w.neighbours,
                    pos: &p.pos,
                    k,
                    density: &mut p.density,
                    work: &mut w.dfsph,
                    isa,
                }),
                Stage::Divergence | Stage::Pressure => {
                    let (kind, slot, step_dt) = match pass.stage {
                        // The divergence of the velocities the last step left, over its dt.
                        Stage::Divergence => {
                            let last = if self.step == 0 { self.params.dt } else { self.solves.dt };
                            (dfsph::Kind::Divergence, 1, last)
                        }
                        _ => (dfsph::Kind::Density, 0, dt),
                    };
                    w.kappa.clear();
                    w.kappa.extend(p.warm.iter().map(|s| s[slot]));
                    let solve = dfsph::solve(dfsph::SolveIo {
                        nb: &w.neighbours,
                        k,
                        density: &p.density,
                        vel: &mut p.vel,
                        kappa: &mut w.kappa,
                        work: &mut w.dfsph,
                        dt: R::c(step_dt),
                        kind,
                    });
                    for (s, &kappa) in p.warm.iter_mut().zip(&w.kappa) {
                        s[slot] = kappa;
                    }
                    self.solves.capped += u64::from(solve.capped);
                    match kind {
                        dfsph::Kind::Divergence => self.solves.divergence = solve,
                        dfsph::Kind::Density => {
                            self.solves.density = solve;
                            // The pressure the density solve applied, p = κ ρ².
                            for ((pr, &kappa), &rho) in p.pressure.iter_mut().zip(&w.dfsph.applied).zip(&p.density) {
                                *pr = kappa * rho * rho;
                            }
                        }
                    }
                }
                Stage::TimeStep => dt = advect::time_step(k, &p.vel, &p.accel, self.time, until),
                Stage::Predict => advect::predict(&p.accel, &mut p.vel, R::c(dt)),
                Stage::Advect => {
                    advect::advect(advect::Io { k, env: &env, pos: &mut p.pos, vel: &mut p.vel, dt: R::c(dt) })
                }
                Stage::Integrate => {
                    let first = self.step == 0;
                    integrate::run(integrate::Io {
                        k,
                        env: &env,
                        accel: &p.accel,
                        pos: &mut p.pos,
                        vel: &mut p.vel,
                        first,
                    });
                }
            }
        }
        self.step += 1;
        if self.consts.dfsph.is_some() {
            self.solves.dt = dt;
            let s = &mut self.solves;
            s.totals.add(dt, &s.divergence, &s.density);
            // Land exactly: the last step to a target is its remainder.
            self.time = match until {
                Some(t) if (t - (self.time + dt)).abs() <= 1e-12 * t.abs().max(1.0) => t,
                _ => self.time + dt,
            };
        } else {
            self.time = self.step as f64 * self.params.dt;
        }
        let summary = self.summary(env.gravity);
        self.log.push(summary);
    }

    /// The health check's summary of the particles now, under `gravity`; the CPU twin
    /// of the GPU's per-step `health` pass.
    pub fn summary(&self, gravity: [f64; 3]) -> Summary {
        let p = &self.particles;
        let at = Sample { pos: &p.pos, vel: &p.vel, density: &p.density, id: &p.id };
        let s = Summary::of(&self.params, self.step, self.time, gravity, at, 0.0);
        Summary { density_capped: self.consts.dfsph.is_some() && self.solves.density.capped, ..s }
    }

    /// The particles in id order, as f32.
    pub fn state(&self) -> State {
        let p = &self.particles;
        let n = p.pos.len();
        let mut s = State {
            dim: self.params.dim,
            time: self.time,
            step: self.step,
            pos: vec![[0.0; 3]; n],
            vel: vec![[0.0; 3]; n],
            density: vec![0.0; n],
            pressure: vec![0.0; n],
        };
        let f = |v: Vec3<R>| v.to_f64().map(|x| x as f32);
        for (i, &id) in p.id.iter().enumerate() {
            let id = id as usize;
            s.pos[id] = f(p.pos[i]);
            s.vel[id] = f(p.vel[i]);
            s.density[id] = p.density[i].f64() as f32;
            s.pressure[id] = p.pressure[i].f64() as f32;
        }
        s
    }
}
