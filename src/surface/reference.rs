//! The reference surface and the quality figures (docs/surface.md): marching cubes of
//! the same field (each cube split into six tetrahedra about its main diagonal, so no
//! case is ambiguous and the mesh is closed), then the distance of each surfel to that
//! mesh and the share of the mesh's area that surfels cover.

use super::field::Cloud;
use super::{FieldKind, Surfel};
use crate::sim::real::Vec3;
use rayon::prelude::*;
use std::collections::HashMap;

/// A triangle mesh.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub vertices: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

/// A mesh vertex on the grid edge between two grid vertices (their ids, smaller first).
type EdgeVertex = (usize, usize, [f64; 3]);
type Tri = [EdgeVertex; 3];

/// Cube corners as (x, y, z) bits; the six tetrahedra share the diagonal 0–7.
const TETS: [[usize; 4]; 6] = [[0, 1, 3, 7], [0, 3, 2, 7], [0, 2, 6, 7], [0, 6, 4, 7], [0, 4, 5, 7], [0, 5, 1, 7]];

/// The value whose positive side is the inside: c − iso, or iso − φ.
fn inside_value(cloud: &Cloud<f64>, kind: FieldKind, iso: f64, q: Vec3<f64>) -> f64 {
    let v = cloud.field(kind, q).value;
    match kind {
        FieldKind::Colour => v - iso,
        FieldKind::ZhuBridson => iso - v,
    }
}

/// The level set `field = iso` over the particles' bounding box grown by the support,
/// within the container's bounding box, on cubes of side `cell`. Triangles face out.
pub fn marching_cubes(cloud: &Cloud<f64>, kind: FieldKind, iso: f64, cell: f64) -> Mesh {
    let support = cloud.consts.kernels.support;
    let c = &cloud.container;
    let (blo, bhi) = ((c.centre - c.half).to_f64(), (c.centre + c.half).to_f64());
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &cloud.pos {
        for (a, x) in p.to_f64().iter().enumerate() {
            lo[a] = lo[a].min(x - support - cell).max(blo[a]);
            hi[a] = hi[a].max(x + support + cell).min(bhi[a]);
        }
    }
    if cloud.pos.is_empty() {
        return Mesh::default();
    }
    let n: [usize; 3] = [0, 1, 2].map(|a| (((hi[a] - lo[a]) / cell).ceil() as usize).max(1));
    let vid = |i: usize, j: usize, k: usize| i + (n[0] + 1) * (j + (n[1] + 1) * k);
    let point = |v: usize| {
        let (i, j, k) = (v % (n[0] + 1), (v / (n[0] + 1)) % (n[1] + 1), v / ((n[0] + 1) * (n[1] + 1)));
        [lo[0] + i as f64 * cell, lo[1] + j as f64 * cell, lo[2] + k as f64 * cell]
    };
    let total = (n[0] + 1) * (n[1] + 1) * (n[2] + 1);
    let values: Vec<f64> =
        (0..total).into_par_iter().map(|v| inside_value(cloud, kind, iso, Vec3::from_f64(point(v)))).collect();
    // Each z layer of cubes on its own thread; edge vertices are merged afterwards.
    let layers: Vec<Vec<Tri>> = (0..n[2])
        .into_par_iter()
        .map(|k| {
            let mut tris = Vec::new();
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let corner = |b: usize| vid(i + (b & 1), j + ((b >> 1) & 1), k + ((b >> 2) & 1));
                    for tet in TETS {
                        let ids = tet.map(corner);
                        tet_triangles(&ids, &values, &point, &mut tris);
                    }
                }
            }
            tris
        })
        .collect();
    let mut mesh = Mesh::default();
    let mut index: HashMap<(usize, usize), u32> = HashMap::new();
    for tri in layers.into_iter().flatten() {
        let t = tri.map(|(a, b, p)| {
            *index.entry((a, b)).or_insert_with(|| {
                mesh.vertices.push(p);
                (mesh.vertices.len() - 1) as u32
            })
        });
        if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
            mesh.triangles.push(t);
        }
    }
    mesh
}

/// The triangles of one tetrahedron (vertices keyed by their grid edge), facing from
/// the inside corners to the outside ones.
fn tet_triangles(ids: &[usize; 4], values: &[f64], point: &impl Fn(usize) -> [f64; 3], out: &mut Vec<Tri>) {
    let inside: Vec<usize> = (0..4).filter(|&t| values[ids[t]] > 0.0).collect();
    let outside: Vec<usize> = (0..4).filter(|&t| values[ids[t]] <= 0.0).collect();
    if inside.is_empty() || outside.is_empty() {
        return;
    }
    let cross = |a: usize, b: usize| {
        let (va, vb) = (ids[a], ids[b]);
        let (fa, fb) = (values[va], values[vb]);
        let t = fa / (fa - fb);
        let (pa, pb) = (point(va), point(vb));
        let p = [0, 1, 2].map(|x| pa[x] + t * (pb[x] - pa[x]));
        (va.min(vb), va.max(vb), p)
    };
    let centroid = |set: &[usize]| {
        let mut c = [0.0; 3];
        for &t in set {
            let p = point(ids[t]);
            (0..3).for_each(|x| c[x] += p[x] / set.len() as f64);
        }
        c
    };
    let (ci, co) = (centroid(&inside), centroid(&outside));
    let out_dir = [co[0] - ci[0], co[1] - ci[1], co[2] - ci[2]];
    let mut emit = |mut t: Tri| {
        if dot(normal(t[0].2, t[1].2, t[2].2), out_dir) < 0.0 {
            t.swap(1, 2);
        }
        out.push(t);
    };
    match (inside.len(), outside.len()) {
        (1, 3) => emit([cross(inside[0], outside[0]), cross(inside[0], outside[1]), cross(inside[0], outside[2])]),
        (3, 1) => emit([cross(outside[0], inside[0]), cross(outside[0], inside[1]), cross(outside[0], inside[2])]),
        _ => {
            let (a, b, c, d) = (inside[0], inside[1], outside[0], outside[1]);
            let (ac, ad, bc, bd) = (cross(a, c), cross(a, d), cross(b, c), cross(b, d));
            emit([ac, ad, bd]);
            emit([ac, bd, bc]);
        }
    }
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
    /// answer is certain (items beyond `ring` cells are at least `ring · cell` away).
    pub fn nearest(&self, p: [f64; 3], max_ring: i64, dist: impl Fn(u32) -> f64) -> Option<(u32, f64)> {
        let mut best: Option<(u32, f64)> = None;
        for ring in 1..=max_ring.max(1) {
            self.near(p, ring, |i| {
                let d = dist(i);
                if best.is_none_or(|(_, b)| d < b) {
                    best = Some((i, d));
                }
            });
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
