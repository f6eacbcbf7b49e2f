//! Shared by the surface tests: small scenes of fluid at rest.

#![allow(dead_code)]

use sphview::scene::Scene;
use sphview::scene::init;
use sphview::sim::params::Params;

/// A scene from its fluid shapes (TOML tables), in a unit box, h = 0.1, spacing h/2.
pub fn scene(dim: u32, shapes: &str) -> Scene {
    let (cmin, cmax) = if dim == 3 { ("[0.0, 0.0, 0.0]", "[1.0, 1.0, 1.0]") } else { ("[0.0, 0.0]", "[1.0, 1.0]") };
    let text = format!(
        "title = \"surface\"\ndimension = {dim}\nduration = 1.0\ndt = 0.0005\n\
         [container]\nmin = {cmin}\nmax = {cmax}\ncorner_radius = 0.05\n\
         [fluid]\nspacing = 0.05\nrest_density = 1000.0\n{shapes}\n\
         [sph]\nh = 0.1\neos = {{ kind = \"linear\", k = 100.0 }}\nviscosity = {{ kind = \"laplacian\", mu = 0.5 }}\n\
         [wall]\nstiffness = 500000.0\ndamping_ratio = 0.2\n[timeline]\ngravity = [[0.0, 9.81]]\n"
    );
    match Scene::parse(&text, "surface test") {
        Ok(s) => s,
        Err(e) => panic!("test scene: {e}"),
    }
}

/// A ball of radius `r` at the box's centre.
pub fn ball(r: f64) -> Scene {
    scene(3, &format!("[[fluid.ball]]\ncentre = [0.5, 0.5, 0.5]\nradius = {r}\n"))
}

/// A flat layer on the floor, `top` high.
pub fn layer(dim: u32, top: f64) -> Scene {
    if dim == 3 {
        scene(3, &format!("[[fluid.block]]\nmin = [0.1, 0.0, 0.1]\nmax = [0.9, {top}, 0.9]\n"))
    } else {
        scene(2, &format!("[[fluid.block]]\nmin = [0.1, 0.0]\nmax = [0.9, {top}]\n"))
    }
}

/// The scene's parameters and initial positions, as f32.
pub fn points(s: &Scene) -> (Params, Vec<[f32; 3]>) {
    let p = Params::new(s);
    let pts = init::lattice_points(s).iter().map(|q| q.map(|x| x as f32)).collect();
    (p, pts)
}

/// A ball of radius `r` at (0.5, 0.5, 0.5) built of concentric Fibonacci shells `dr`
/// apart (a smooth surface, unlike a lattice's steps), and `ball(r)`'s parameters.
pub fn shell_ball(r: f64, dr: f64) -> (Params, Vec<[f32; 3]>) {
    let p = Params::new(&ball(r));
    let mut pts = vec![[0.5f32; 3]];
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let shells = (r / dr).round() as usize;
    for s in 1..=shells {
        let rs = r * s as f64 / shells as f64;
        let k = ((4.0 * std::f64::consts::PI * rs * rs / (dr * dr)).round() as usize).max(1);
        for i in 0..k {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / k as f64;
            let t = (1.0 - z * z).sqrt();
            let a = golden * i as f64;
            pts.push([0.5 + rs * t * a.cos(), 0.5 + rs * t * a.sin(), 0.5 + rs * z].map(|x| x as f32));
        }
    }
    (p, pts)
}

/// A 2D column of water 0.4 wide and 0.4 deep in a 0.4 × 0.6 box (1 600 particles).
pub fn column() -> Scene {
    let text = "title = \"column\"\ndimension = 2\nduration = 1.0\ndt = 0.0002\n\
        [container]\nmin = [0.0, 0.0]\nmax = [0.4, 0.6]\ncorner_radius = 0.02\n\
        [fluid]\nspacing = 0.01\nrest_density = 1000.0\n[[fluid.block]]\nmin = [0.0, 0.0]\nmax = [0.4, 0.4]\n\
        [sph]\nh = 0.02\neos = { kind = \"linear\", k = 100.0 }\nviscosity = { kind = \"laplacian\", mu = 0.5 }\n\
        [wall]\nstiffness = 500000.0\ndamping_ratio = 0.2\n[timeline]\ngravity = [[0.0, 9.81]]\n";
    match Scene::parse(text, "column") {
        Ok(s) => s,
        Err(e) => panic!("column scene: {e}"),
    }
}

/// For each point of `a`, the distance to the nearest point of `b`.
pub fn nearest_distances(a: &[[f32; 3]], b: &[[f32; 3]], cell: f64) -> Vec<f64> {
    use sphview::surface::reference::Buckets;
    let pts: Vec<[f64; 3]> = b.iter().map(|p| p.map(f64::from)).collect();
    let buckets = Buckets::of_points(cell, &pts);
    a.iter()
        .map(|p| {
            let p = p.map(f64::from);
            buckets
                .nearest(p, 64, |i| {
                    let q = pts[i as usize];
                    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
                })
                .map_or(f64::INFINITY, |(_, d)| d)
        })
        .collect()
}

/// Least-squares slope of y on x and the coefficient of determination R².
pub fn fit(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    let syy: f64 = y.iter().map(|b| (b - my) * (b - my)).sum();
    (sxy / sxx, sxy * sxy / (sxx * syy))
}
