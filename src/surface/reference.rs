//! The reference surface and the quality figures (docs/surface.md): marching cubes of
//! the same field (splashsurf_lib's), then the distance of each surfel to that mesh and
//! the share of the mesh's area that surfels cover.

use super::field::Cloud;
use super::{FieldKind, SurfaceError, Surfel};
use crate::number::short;
use crate::sim::real::Vec3;
use rayon::prelude::*;
use splashsurf_lib::marching_cubes::triangulate_density_map;
use splashsurf_lib::nalgebra::Vector3;
use splashsurf_lib::{DensityMap, UniformGrid};
use std::collections::HashMap;

/// A triangle mesh.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub vertices: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

/// The value whose positive side is the inside: c − iso, or iso − φ.
fn inside_value(cloud: &Cloud<f64>, kind: FieldKind, iso: f64, q: Vec3<f64>) -> f64 {
    let v = cloud.value(kind, q);
    match kind {
        FieldKind::Colour => v - iso,
        FieldKind::ZhuBridson => iso - v,
    }
}

/// The level set `field = iso` over the particles' bounding box grown by the support,
/// within the container's bounding box, on cubes of side `cell`: the field sampled at
/// the grid points here, triangulated by splashsurf_lib's marching cubes (a well-kept
/// implementation, rather than our own).
pub fn marching_cubes(cloud: &Cloud<f64>, kind: FieldKind, iso: f64, cell: f64) -> Result<Mesh, SurfaceError> {
    if cloud.pos.is_empty() {
        return Ok(Mesh::default());
    }
    let bounds = cloud.container.bounds();
    let support = cloud.consts.kernels.support;
    let (lo, cubes) = reference_grid(bounds, support, cell, cloud.pos.iter().map(|p| p.to_f64()))?;
    let reference = |e: String| SurfaceError::Reference(e);
    let grid = UniformGrid::<i64, f64>::new(&Vector3::new(lo[0], lo[1], lo[2]), &cubes, cell)
        .map_err(|e| reference(e.to_string()))?;
    // splashsurf's point order: z fastest, then y, then x.
    let np = cubes.map(|n| (n + 1) as usize);
    let values: Vec<f64> = (0..np[0] * np[1] * np[2])
        .into_par_iter()
        .map(|v| {
            let (i, j, k) = (v / (np[1] * np[2]), (v / np[2]) % np[1], v % np[2]);
            let q = [lo[0] + i as f64 * cell, lo[1] + j as f64 * cell, lo[2] + k as f64 * cell];
            inside_value(cloud, kind, iso, Vec3::from_f64(q))
        })
        .collect();
    let tri = triangulate_density_map(&grid, &DensityMap::from(values), 0.0).map_err(|e| reference(e.to_string()))?;
    Ok(Mesh {
        vertices: tri.vertices.iter().map(|v| [v.x, v.y, v.z]).collect(),
        triangles: tri.triangles.iter().map(|t| t.map(|i| i as u32)).collect(),
    })
}

/// The most grid points of the reference (f64 field values: 256 MiB), ≈ 320³.
pub const MAX_REFERENCE_POINTS: u64 = 1 << 25;

/// The reference's grid over `points`' box grown by the support and a cube, within the
/// container's box `bounds`: its lower corner and its cubes per axis. A grid of more
/// than [`MAX_REFERENCE_POINTS`] points is an error, before anything is sampled.
pub fn reference_grid(
    (blo, bhi): ([f64; 3], [f64; 3]),
    support: f64,
    cell: f64,
    points: impl Iterator<Item = [f64; 3]>,
) -> Result<([f64; 3], [i64; 3]), SurfaceError> {
    if !(cell.is_finite() && cell > 0.0) {
        return Err(SurfaceError::Param { what: "the reference cube side", expected: "> 0", got: short(cell) });
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for (a, x) in p.iter().enumerate() {
            lo[a] = lo[a].min(x - support - cell).max(blo[a]);
            hi[a] = hi[a].max(x + support + cell).min(bhi[a]);
        }
    }
    let per_axis = [0, 1, 2].map(|a| ((hi[a] - lo[a]) / cell).ceil().max(1.0));
    let points: f64 = per_axis.iter().map(|n| n + 1.0).product();
    if points > MAX_REFERENCE_POINTS as f64 {
        return Err(SurfaceError::Reference(format!(
            "a cube side of {} m makes {} grid points, over the limit of {MAX_REFERENCE_POINTS}: choose a larger cube side",
            short(cell),
            short(points)
        )));
    }
    Ok((lo, per_axis.map(|n| n as i64)))
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn normal(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> [f64; 3] {
    cross3(sub(b, a), sub(c, a))
}

impl Mesh {
    pub fn area(&self, t: &[u32; 3]) -> f64 {
        let [a, b, c] = t.map(|i| self.vertices[i as usize]);
        dot(normal(a, b, c), normal(a, b, c)).sqrt() * 0.5
    }

    fn centroid(&self, t: &[u32; 3]) -> [f64; 3] {
        let [a, b, c] = t.map(|i| self.vertices[i as usize]);
        [0, 1, 2].map(|x| (a[x] + b[x] + c[x]) / 3.0)
    }

    /// Wavefront OBJ text.
    pub fn write_obj(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        writeln!(w, "# sphview marching-cubes reference surface")?;
        for v in &self.vertices {
            writeln!(w, "v {} {} {}", v[0], v[1], v[2])?;
        }
        for t in &self.triangles {
            writeln!(w, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
        }
        Ok(())
    }
}

/// The distance from `p` to triangle abc (Ericson, Real-Time Collision Detection §5.1.5).
pub fn point_triangle_distance(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    let at = |u: f64, v: f64| {
        let q = [0, 1, 2].map(|x| a[x] + u * ab[x] + v * ac[x]);
        dot(sub(p, q), sub(p, q)).sqrt()
    };
    if d1 <= 0.0 && d2 <= 0.0 {
        return at(0.0, 0.0);
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return at(1.0, 0.0);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return at(d1 / (d1 - d3), 0.0);
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return at(0.0, 1.0);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return at(0.0, d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return at(1.0 - w, w);
    }
    let denom = 1.0 / (va + vb + vc);
    at(vb * denom, vc * denom)
}

/// Items bucketed by the cells of side `cell` that their bounding boxes touch.
pub struct Buckets {
    cell: f64,
    map: HashMap<[i64; 3], Vec<u32>>,
}

impl Buckets {
    pub fn new(cell: f64, boxes: impl Iterator<Item = ([f64; 3], [f64; 3])>) -> Self {
        let mut map: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
        let key = |x: f64| (x / cell).floor() as i64;
        for (i, (lo, hi)) in boxes.enumerate() {
            for z in key(lo[2])..=key(hi[2]) {
                for y in key(lo[1])..=key(hi[1]) {
                    for x in key(lo[0])..=key(hi[0]) {
                        map.entry([x, y, z]).or_default().push(i as u32);
                    }
                }
            }
        }
        Self { cell, map }
    }

    /// Points as zero-size boxes.
    pub fn of_points(cell: f64, points: &[[f64; 3]]) -> Self {
        Self::new(cell, points.iter().map(|&p| (p, p)))
    }

    /// Calls `f` with the items of the cells within `ring` cells of `p`'s (each item
    /// may come more than once).
    pub fn near(&self, p: [f64; 3], ring: i64, mut f: impl FnMut(u32)) {
        let c = p.map(|x| (x / self.cell).floor() as i64);
        for z in c[2] - ring..=c[2] + ring {
            for y in c[1] - ring..=c[1] + ring {
                for x in c[0] - ring..=c[0] + ring {
                    if let Some(v) = self.map.get(&[x, y, z]) {
                        v.iter().for_each(|&i| f(i));
                    }
                }
            }
        }
    }

    /// The smallest `dist(item)` over all items, growing the search ring until the
    /// answer is certain (items beyond `ring` cells are at least `ring · cell` away),
    /// up to `max_ring`. Ring r costs (2r + 1)³ lookups, so once the rings have cost
    /// more lookups than there are cells with items, every item is looked at instead:
    /// a point far from all items costs one pass over them, never ring⁴.
    pub fn nearest(&self, p: [f64; 3], max_ring: i64, dist: impl Fn(u32) -> f64) -> Option<(u32, f64)> {
        let update = |best: &mut Option<(u32, f64)>, i: u32| {
            let d = dist(i);
            if best.is_none_or(|(_, b)| d < b) {
                *best = Some((i, d));
            }
        };
        let mut best: Option<(u32, f64)> = None;
        let mut lookups = 0u64;
        for ring in 1..=max_ring.max(1) {
            lookups += (2 * ring as u64 + 1).pow(3);
            if lookups > self.map.len() as u64 {
                self.map.values().flatten().for_each(|&i| update(&mut best, i));
                return best;
            }
            self.near(p, ring, |i| update(&mut best, i));
            if best.is_some_and(|(_, d)| d <= ring as f64 * self.cell) {
                break;
            }
        }
        best
    }
}

/// How well surfels represent a reference mesh, distances in units of h.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Quality {
    pub surfels: usize,
    pub triangles: usize,
    pub mesh_area: f64,
    pub mean_distance: f64,
    pub max_distance: f64,
    /// Share of the mesh area whose triangle centroids lie within one splat radius of
    /// some surfel's centre.
    pub coverage: f64,
}

impl Quality {
    pub fn measure(mesh: &Mesh, surfels: &[Surfel], h: f64) -> Self {
        let mut q = Quality { surfels: surfels.len(), triangles: mesh.triangles.len(), ..Default::default() };
        if mesh.triangles.is_empty() || surfels.is_empty() {
            return q;
        }
        let tri = |t: &[u32; 3]| t.map(|i| mesh.vertices[i as usize]);
        let boxes = mesh.triangles.iter().map(|t| {
            let v = tri(t);
            ([0, 1, 2].map(|x| v[0][x].min(v[1][x]).min(v[2][x])), [0, 1, 2].map(|x| v[0][x].max(v[1][x]).max(v[2][x])))
        });
        let tris = Buckets::new(h, boxes);
        let d: Vec<f64> = surfels
            .par_iter()
            .map(|s| {
                let p = s.pos.map(f64::from);
                tris.nearest(p, 1 << 12, |i| {
                    let [a, b, c] = tri(&mesh.triangles[i as usize]);
                    point_triangle_distance(p, a, b, c)
                })
                .map_or(f64::INFINITY, |(_, d)| d)
            })
            .collect();
        q.mean_distance = d.iter().sum::<f64>() / d.len() as f64 / h;
        q.max_distance = d.iter().cloned().fold(0.0, f64::max) / h;
        let rmax = surfels.iter().map(|s| f64::from(s.radius)).fold(0.0, f64::max);
        let centres: Vec<[f64; 3]> = surfels.iter().map(|s| s.pos.map(f64::from)).collect();
        let points = Buckets::of_points(rmax.max(1e-12), &centres);
        let (covered, total) = mesh
            .triangles
            .par_iter()
            .map(|t| {
                let (a, c) = (mesh.area(t), mesh.centroid(t));
                let mut hit = false;
                points.near(c, 1, |i| {
                    let s = &surfels[i as usize];
                    let e = sub(c, centres[i as usize]);
                    hit |= dot(e, e) <= f64::from(s.radius) * f64::from(s.radius);
                });
                (if hit { a } else { 0.0 }, a)
            })
            .reduce(|| (0.0, 0.0), |x, y| (x.0 + y.0, x.1 + y.1));
        q.mesh_area = total;
        q.coverage = if total > 0.0 { covered / total } else { 0.0 };
        q
    }
}
