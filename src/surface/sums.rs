//! The particles the surface fields sum over, and the sums (docs/surface.md, "The
//! fields"). Every particle that is not spray, by axis, in the order of the surface's
//! grid (the CPU solver's, of cells of half the support; the GPU's are of the support); a point's candidates are copied in whole groups of LANES and summed in fixed lanes,
//! as the CPU density does (src/sim/cpu/density.rs): the sums vectorise, and the
//! portable and the AVX2 builds add in the same order. The GPU sums the same terms in
//! its own cell order, so the two agree to rounding.

use crate::sim::cpu::grid::Grid;
use crate::sim::cpu::simd::{Isa, LANES, Lanes, total, total3};
use crate::sim::real::{Real, Vec3};

/// Where the padding sits: far beyond every support, and finite, so that its offset
/// times its zero weight is 0, not NaN.
const FAR: f64 = 1e30;
/// Candidates gathered before their terms are summed in one go.
const BLOCK: usize = 64;

pub struct FieldParticles<R> {
    grid: Grid,
    /// Positions by axis and m/ρ, LANES of padding at the end (at [`FAR`]: no term).
    x: Vec<R>,
    y: Vec<R>,
    z: Vec<R>,
    volume: Vec<R>,
    isa: Isa,
}

/// Zhu–Bridson's sums at q, d_j = q_j − q and K_j = (1 − |d_j|²/s²)³: Σ K, Σ K d and,
/// for the gradient, Σ ∇K and m[a] = Σ ∂K/∂q_a d.
#[derive(Clone, Copy, Debug)]
pub struct ZbSums<R> {
    pub k: R,
    pub kd: Vec3<R>,
    pub grad_k: Vec3<R>,
    pub m: [Vec3<R>; 3],
}

/// The colour field's sums: Σ V_j W(q − q_j) and its gradient.
#[derive(Clone, Copy, Debug)]
pub struct ColourSums<R> {
    pub value: R,
    pub grad: Vec3<R>,
}

/// The waiting candidates, by axis.
struct Block<R> {
    x: [R; BLOCK],
    y: [R; BLOCK],
    z: [R; BLOCK],
    v: [R; BLOCK],
    n: usize,
}

/// The bounding box of `qs`.
fn bounds<R: Real>(qs: &[Vec3<R>]) -> (Vec3<R>, Vec3<R>) {
    qs.iter().fold((qs[0], qs[0]), |(lo, hi), &q| (lo.zip(q, |a, b| a.min(b)), hi.zip(q, |a, b| a.max(b))))
}

impl<R: Real> FieldParticles<R> {
    /// The particles of `grid` (sorted into it: `pos`, with volumes `volume`), less
    /// those flagged `spray`; the order stays the grid's, so no sort is needed.
    pub fn new(grid: &Grid, pos: &[Vec3<R>], volume: &[R], spray: &[bool]) -> Self {
        // kept_before[i]: the particles before sorted i that are kept.
        let kept_before: Vec<u32> = std::iter::once(0)
            .chain(spray.iter().scan(0u32, |k, &s| {
                *k += u32::from(!s);
                Some(*k)
            }))
            .collect();
        let mut grid = grid.clone();
        for c in grid.cell_start.iter_mut() {
            *c = kept_before[*c as usize];
        }
        let kept = |v: &dyn Fn(usize) -> R, pad: R| -> Vec<R> {
            let mut out: Vec<R> = (0..pos.len()).filter(|&i| !spray[i]).map(v).collect();
            out.resize(out.len() + LANES, pad);
            out
        };
        let far = R::c(FAR);
        Self {
            x: kept(&|i| pos[i].x, far),
            y: kept(&|i| pos[i].y, far),
            z: kept(&|i| pos[i].z, far),
            volume: kept(&|i| volume[i], R::zero()),
            grid,
            isa: Isa::detect(),
        }
    }

    /// Copies the candidates of `q` into `b` in whole groups, calling `flush` whenever
    /// the block could overflow and at the end.
    #[inline(always)]
    fn gather(&self, q: Vec3<R>, b: &mut Block<R>, flush: impl FnMut(&mut Block<R>)) {
        self.gather_near(q, q, b, flush);
    }

    /// [`Self::gather`] for every point of the box [lo, hi] at once (at most two cells wide).
    #[inline(always)]
    fn gather_near(&self, lo: Vec3<R>, hi: Vec3<R>, b: &mut Block<R>, mut flush: impl FnMut(&mut Block<R>)) {
        self.grid.for_each_run_near(
            lo,
            hi,
            #[inline(always)]
            |run| {
                // Read past the run's end (the axes are padded): the next copy overwrites
                // what lies beyond, and the flush moves the rest of the last group to FAR.
                let mut j = run.start;
                while j < run.end {
                    if b.n + LANES > BLOCK {
                        flush(b);
                    }
                    let (a, e) = (b.n, b.n + LANES);
                    b.x[a..e].copy_from_slice(&self.x[j..j + LANES]);
                    b.y[a..e].copy_from_slice(&self.y[j..j + LANES]);
                    b.z[a..e].copy_from_slice(&self.z[j..j + LANES]);
                    b.v[a..e].copy_from_slice(&self.volume[j..j + LANES]);
                    let take = LANES.min(run.end - j);
                    b.n += take;
                    j += take;
                }
            },
        );
        if b.n > 0 {
            flush(b);
        }
    }

    fn block() -> Block<R> {
        let z = [R::zero(); BLOCK];
        Block { x: [R::c(FAR); BLOCK], y: z, z, v: z, n: 0 }
    }

    /// Zhu–Bridson's sums at `q` for support² = 1/`inv2`; the gradient's only when `GRAD`.
    pub fn zhu_bridson<const GRAD: bool>(&self, q: Vec3<R>, inv2: R) -> ZbSums<R> {
        self.isa.run(
            #[inline(always)]
            || {
                let mut acc = ZbLanes::default();
                let mut b = Self::block();
                self.gather(
                    q,
                    &mut b,
                    #[inline(always)]
                    |b| acc.add::<GRAD>(b, q, inv2),
                );
                acc.total()
            },
        )
    }

    /// The sums `acc` at the G points `qs`, which lie within two cells of each other (so
    /// that the grid's spans fit): their candidates gathered once, each point's terms
    /// added to its own lanes by `add(acc, block, used, q)` in the build of the CPU's
    /// instruction set (marching spheres tests a template's neighbouring points this way).
    #[inline(always)]
    fn many<A, const G: usize>(
        &self,
        qs: &[Vec3<R>; G],
        mut acc: [A; G],
        add: impl Fn(&mut A, &Block<R>, usize, Vec3<R>),
    ) -> [A; G] {
        self.isa.run(
            #[inline(always)]
            || {
                let (lo, hi) = bounds(qs);
                let mut b = Self::block();
                self.gather_near(
                    lo,
                    hi,
                    &mut b,
                    #[inline(always)]
                    |b| {
                        let used = b.n.div_ceil(LANES) * LANES;
                        b.x[b.n..used].fill(R::c(FAR));
                        for (a, &q) in acc.iter_mut().zip(qs) {
                            add(a, b, used, q);
                        }
                        b.n = 0;
                    },
                );
                acc
            },
        )
    }

    /// Zhu–Bridson's value sums (Σ K, Σ K d) at the G points `qs` (see [`Self::many`]).
    pub fn zhu_bridson_values<const G: usize>(&self, qs: &[Vec3<R>; G], inv2: R) -> [ZbSums<R>; G] {
        let acc = std::array::from_fn(|_| ZbLanes::default());
        self.many(
            qs,
            acc,
            #[inline(always)]
            |a, b, used, q| a.add_terms::<false>(b, used, q, inv2),
        )
        .map(|a| a.total())
    }

    /// The colour field's values at the G points `qs` (see [`Self::many`]).
    pub fn colour_values<const G: usize>(&self, qs: &[Vec3<R>; G], support2: R, poly6_c: R) -> [R; G] {
        let acc = std::array::from_fn(|_| ColourLanes::default());
        self.many(
            qs,
            acc,
            #[inline(always)]
            |a, b, used, q| a.add_terms::<false>(b, used, q, support2, poly6_c),
        )
        .map(|a| total(&a.value))
    }

    /// The colour field's sums at `q` with poly6 `c (s² − r²)³`; the gradient's only when `GRAD`.
    pub fn colour<const GRAD: bool>(&self, q: Vec3<R>, support2: R, poly6_c: R) -> ColourSums<R> {
        self.isa.run(
            #[inline(always)]
            || {
                let mut acc = ColourLanes::default();
                let mut b = Self::block();
                self.gather(
                    q,
                    &mut b,
                    #[inline(always)]
                    |b| acc.add::<GRAD>(b, q, support2, poly6_c),
                );
                ColourSums { value: total(&acc.value), grad: total3(&acc.grad) }
            },
        )
    }
}

/// [`ZbSums`] in lanes.
struct ZbLanes<R> {
    k: Lanes<R>,
    kd: [Lanes<R>; 3],
    gk: [Lanes<R>; 3],
    m: [[Lanes<R>; 3]; 3],
}

impl<R: Real> Default for ZbLanes<R> {
    fn default() -> Self {
        let z = [R::zero(); LANES];
        Self { k: z, kd: [z; 3], gk: [z; 3], m: [[z; 3]; 3] }
    }
}

impl<R: Real> ZbLanes<R> {
    /// Adds the block's terms and empties it. (A method, not a closure's body, so that
    /// it is always inlined into the instruction set's build.)
    #[inline(always)]
    fn add<const GRAD: bool>(&mut self, b: &mut Block<R>, q: Vec3<R>, inv2: R) {
        let used = b.n.div_ceil(LANES) * LANES;
        b.x[b.n..used].fill(R::c(FAR));
        self.add_terms::<GRAD>(b, used, q, inv2);
        b.n = 0;
    }

    /// The terms of the block's first `used` candidates (whole groups, the rest at FAR).
    #[inline(always)]
    fn add_terms<const GRAD: bool>(&mut self, b: &Block<R>, used: usize, q: Vec3<R>, inv2: R) {
        let groups = b.x.chunks_exact(LANES).zip(b.y.chunks_exact(LANES)).zip(b.z.chunks_exact(LANES));
        for ((x, y), z) in groups.take(used / LANES) {
            for t in 0..LANES {
                let d = [x[t] - q.x, y[t] - q.y, z[t] - q.z];
                let u = R::one() - (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) * inv2;
                // A select: beyond the support (and at FAR) the terms are 0.
                let u = if u > R::zero() { u } else { R::zero() };
                let w = u * u * u;
                self.k[t] = self.k[t] + w;
                for (kd, da) in self.kd.iter_mut().zip(d) {
                    kd[t] = kd[t] + da * w;
                }
                if GRAD {
                    let c = R::c(6.0) * u * u * inv2;
                    for a in 0..3 {
                        let ga = d[a] * c;
                        self.gk[a][t] = self.gk[a][t] + ga;
                        for (mb, db) in self.m[a].iter_mut().zip(d) {
                            mb[t] = mb[t] + db * ga;
                        }
                    }
                }
            }
        }
    }

    fn total(&self) -> ZbSums<R> {
        ZbSums {
            k: total(&self.k),
            kd: total3(&self.kd),
            grad_k: total3(&self.gk),
            m: [0, 1, 2].map(|a| total3(&self.m[a])),
        }
    }
}

/// [`ColourSums`] in lanes.
struct ColourLanes<R> {
    value: Lanes<R>,
    grad: [Lanes<R>; 3],
}

impl<R: Real> Default for ColourLanes<R> {
    fn default() -> Self {
        Self { value: [R::zero(); LANES], grad: [[R::zero(); LANES]; 3] }
    }
}

impl<R: Real> ColourLanes<R> {
    /// As [`ZbLanes::add`].
    #[inline(always)]
    fn add<const GRAD: bool>(&mut self, b: &mut Block<R>, q: Vec3<R>, support2: R, poly6_c: R) {
        let used = b.n.div_ceil(LANES) * LANES;
        b.x[b.n..used].fill(R::c(FAR));
        self.add_terms::<GRAD>(b, used, q, support2, poly6_c);
        b.n = 0;
    }

    /// As [`ZbLanes::add_terms`].
    #[inline(always)]
    fn add_terms<const GRAD: bool>(&mut self, b: &Block<R>, used: usize, q: Vec3<R>, support2: R, poly6_c: R) {
        let groups = b.x.chunks_exact(LANES).zip(b.y.chunks_exact(LANES)).zip(b.z.chunks_exact(LANES));
        for (((x, y), z), v) in groups.zip(b.v.chunks_exact(LANES)).take(used / LANES) {
            for t in 0..LANES {
                let d = [q.x - x[t], q.y - y[t], q.z - z[t]];
                let w = support2 - (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                let w = if w > R::zero() { w } else { R::zero() };
                self.value[t] = self.value[t] + v[t] * (poly6_c * w * w * w);
                if GRAD {
                    let c = R::c(-6.0) * poly6_c * w * w;
                    for (g, da) in self.grad.iter_mut().zip(d) {
                        g[t] = g[t] + da * c * v[t];
                    }
                }
            }
        }
    }
}
