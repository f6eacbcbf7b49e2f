//! The neighbour search: the grid's counting sort is a stable permutation with correct
//! cell ranges, and the neighbours the density stage records (with whole rows and end
//! cells beyond the support left out) are exactly those a brute-force search finds.

use sphview::scene::Scene;
use sphview::sim::cpu::{Consts, Particles, density, grid};
use sphview::sim::init;
use sphview::sim::params::Params;

fn scene(dim: u32, kernel: &str) -> Scene {
    let (zmin, zmax) = if dim == 3 { (", 0.0", ", 0.5") } else { ("", "") };
    let text = format!(
        r#"
dimension = {dim}
duration = 1.0
dt = 0.0001
[container]
min = [0.0, 0.0{zmin}]
max = [0.6, 0.5{zmax}]
corner_radius = 0.03
[fluid]
spacing = 0.02
jitter = 0.45
seed = 3
rest_density = 1000.0
[[fluid.block]]
min = [0.0, 0.0{zmin}]
max = [0.6, 0.3{zmax}]
[[fluid.ball]]
centre = [0.3, 0.4{z}]
radius = 0.08
[sph]
h = 0.035
kernel = "{kernel}"
eos = {{ kind = "linear", k = 100.0 }}
"#,
        z = if dim == 3 { ", 0.25" } else { "" }
    );
    Scene::parse(&text, "grid test").expect("valid")
}

#[test]
fn sort_and_neighbours_match_brute_force() {
    for (dim, kernel) in [(2, "muller"), (3, "muller"), (3, "bspline")] {
        let s = scene(dim, kernel);
        let params = Params::new(&s);
        let consts = Consts::<f32>::new(&params);
        let mut p = Particles::<f32>::new(&init::lattice_points(&s));
        let mut g = grid::Grid::new(&params);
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
            assert_eq!(nb.of(i), &brute[..], "{dim}D {kernel}: neighbours of {i}");
            total += brute.len();
        }
        assert!(total > 5 * p.pos.len(), "{dim}D: too few neighbours ({total}) for a meaningful test");
    }
}
