//! The neighbour search: the grid's counting sort is a stable permutation with correct
//! cell ranges, and the neighbours the density stage records (with rows cut to the
//! support sphere's chord) are exactly those a brute-force search finds, on the GPU's
//! cells (side = support) and on the CPU solver's finer ones; and the runs never leave
//! out a true neighbour of any point, on cell faces and beyond the container included.

use crate::support::scenes::{SceneToml, linear};
use proptest::prelude::*;
use sphview::scene::Scene;
use sphview::scene::init;
use sphview::sim::cpu::{Consts, Particles, density, grid};
use sphview::sim::params::Params;
use sphview::sim::real::Vec3;

/// A strongly jittered block filling the floor of a 0.6 × 0.5 (× 0.5) box, a ball above it.
fn scene(dim: u32, kernel: &str) -> Scene {
    let d = dim as usize;
    SceneToml::new(dim)
        .set("dt", 0.0001)
        .set("container.max", &[0.6, 0.5, 0.5][..d])
        .set("container.corner_radius", 0.03)
        .set("fluid.spacing", 0.02)
        .set("fluid.jitter", 0.45)
        .set("fluid.seed", 3)
        .set("fluid.rest_density", 1000.0)
        .block(&[0.0; 3][..d], &[0.6, 0.3, 0.5][..d])
        .ball(&[0.3, 0.4, 0.25][..d], 0.08)
        .set("sph.h", 0.035)
        .set("sph.kernel", kernel)
        .set("sph.eos", linear(100.0))
        .scene("grid test")
}

#[test]
fn sort_and_neighbours_match_brute_force() {
    for (dim, kernel, fine) in [
        (2, "muller", false),
        (3, "muller", false),
        (3, "bspline", false),
        (2, "muller", true),
        (3, "muller", true),
        (3, "bspline", true),
    ] {
        let s = scene(dim, kernel);
        let params = Params::new(&s);
        let consts = Consts::<f32>::new(&params);
        let mut p = Particles::<f32>::new(&init::lattice_points(&s));
        let mut g = if fine { grid::Grid::fine(&params) } else { grid::Grid::new(&params) };
        assert_eq!(g.cell, params.support / if fine { grid::FINE } else { 1.0 });
        grid::build(&mut g, &mut p);
        // A permutation, sorted by cell, with every cell range right.
        let mut ids = p.id.clone();
        ids.sort_unstable();
        assert!(ids.iter().enumerate().all(|(i, &id)| id as usize == i));
        for c in 0..g.cell_count() {
            for i in g.cell_start[c] as usize..g.cell_start[c + 1] as usize {
                assert_eq!(g.linear(g.coords(p.pos[i])) as usize, c, "particle {i} in the wrong cell range");
            }
        }
        let (mut rho, mut pr) = (vec![0.0; p.pos.len()], vec![0.0; p.pos.len()]);
        let nb = density::compute(&g, &p.pos, &consts, &mut rho, &mut pr);
        let mut total = 0;
        for i in 0..p.pos.len() {
            let brute: Vec<u32> = (0..p.pos.len())
                .filter(|&j| j != i && (p.pos[i] - p.pos[j]).norm2() < consts.support2)
                .map(|j| j as u32)
                .collect();
            assert_eq!(nb.of(i), &brute[..], "{dim}D {kernel} fine {fine}: neighbours of {i}");
            total += brute.len();
        }
        assert!(total > 5 * p.pos.len(), "{dim}D: too few neighbours ({total}) for a meaningful test");
    }
}

/// A sorted grid of the test scene's particles, jittered off the lattice.
fn sorted(dim: u32, fine: bool) -> (Params, grid::Grid, Particles<f32>) {
    let params = Params::new(&scene(dim, "muller"));
    let mut p = Particles::<f32>::new(&init::lattice_points(&scene(dim, "muller")));
    let mut g = if fine { grid::Grid::fine(&params) } else { grid::Grid::new(&params) };
    grid::build(&mut g, &mut p);
    (params, g, p)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Every particle within the support of a query point lies in one of its runs:
    /// points anywhere in and around the container (0.1 beyond each side), or snapped
    /// to a cell face, where the chord's rounding matters most.
    #[test]
    fn runs_hold_every_true_neighbour(
        dim in 2u32..=3,
        fine in any::<bool>(),
        u in prop::array::uniform3(-0.1f64..1.1),
        snap in prop::array::uniform3(any::<bool>()),
    ) {
        let (params, g, p) = sorted(dim, fine);
        let support2 = Consts::<f32>::new(&params).support2;
        let ext = [0.6, 0.5, if dim == 3 { 0.5 } else { 0.0 }];
        let mut q = [0.0f64; 3];
        for k in 0..dim as usize {
            q[k] = g.origin[k] + u[k] * ext[k];
            if snap[k] {
                q[k] = g.origin[k] + ((q[k] - g.origin[k]) / g.cell).round() * g.cell;
            }
        }
        let q = Vec3::<f32>::from_f64(q);
        let mut seen = vec![false; p.pos.len()];
        g.for_each_neighbour_run(q, |run| run.for_each(|j| seen[j] = true));
        for (j, x) in p.pos.iter().enumerate() {
            prop_assert!(seen[j] || (q - *x).norm2() >= support2, "{dim}D fine {fine}: {j} at {x:?} missed from {q:?}");
        }
    }

    /// The runs near a box (as density uses for two particles of one row of cells) hold
    /// every particle within the support of either of its corners.
    #[test]
    fn runs_near_a_box_hold_both_corners_neighbours(
        dim in 2u32..=3,
        u in prop::array::uniform3(-0.1f64..1.1),
        across in prop::array::uniform3(0.0f64..1.0),
    ) {
        let (params, g, p) = sorted(dim, true);
        let support2 = Consts::<f32>::new(&params).support2;
        let ext = [0.6, 0.5, if dim == 3 { 0.5 } else { 0.0 }];
        let (mut lo, mut hi) = ([0.0f64; 3], [0.0f64; 3]);
        for k in 0..dim as usize {
            lo[k] = g.origin[k] + u[k] * ext[k];
            // At most a cell wide in y and z, as `for_each_run_near` asks (any width in x).
            hi[k] = lo[k] + across[k] * g.cell * if k == 0 { 2.0 } else { 1.0 };
        }
        let (lo, hi) = (Vec3::<f32>::from_f64(lo), Vec3::<f32>::from_f64(hi));
        let mut seen = vec![false; p.pos.len()];
        g.for_each_run_near(lo, hi, |run| run.for_each(|j| seen[j] = true));
        for (j, x) in p.pos.iter().enumerate() {
            let near = (lo - *x).norm2() < support2 || (hi - *x).norm2() < support2;
            prop_assert!(seen[j] || !near, "{dim}D: {j} at {x:?} missed from [{lo:?}, {hi:?}]");
        }
    }
}
