//! The walls of the incompressible solver as mirror images of the fluid (docs/model.md,
//! incompressible solver, walls): a particle within the support of a face of the box
//! sees, beyond it, the mirror image of every neighbour and of itself, with the
//! original's velocity reflected (free slip) and its stiffness; near an edge or a corner
//! also the images across two and three faces. The fluid with its images is then a
//! symmetric fluid without walls, so the solves hold a particle at a wall as they hold
//! one inside: the images carry the pressure gradient along the wall too, which a wall
//! share that is a function of the distance alone cannot (a column's side rows sank at
//! about g/4). Faces are the sharp box's; a rounded corner is taken as sharp.

use super::Consts;
use crate::sim::real::{Real, Vec3};

/// One image: of particle `j`, across the faces in `mask` (bit a: axis a), at
/// distance `r` from the particle that sees it, with m∇W(x_i − x_j') there.
#[derive(Clone, Copy, Debug)]
pub struct Ghost<R> {
    pub j: u32,
    pub mask: u8,
    pub r: R,
    pub grad: Vec3<R>,
}

/// The images each particle of a chunk sees, in one list with offsets.
#[derive(Clone, Debug, Default)]
pub struct Ghosts<R> {
    list: Vec<Ghost<R>>,
    offsets: Vec<u32>,
}

/// What a particle's images add to its density and to the sums of α.
pub struct Share<R> {
    pub density: R,
    pub sum: Vec3<R>,
    pub sum2: R,
}

impl<R: Real> Ghosts<R> {
    /// Empties the lists before a chunk is gathered.
    pub fn clear(&mut self) {
        self.list.clear();
        self.offsets.clear();
        self.offsets.push(0);
    }

    /// Ends the current particle's list.
    pub fn close(&mut self) {
        self.offsets.push(self.list.len() as u32);
    }

    /// The images particle `l` of the chunk sees.
    pub fn of(&self, l: usize) -> &[Ghost<R>] {
        &self.list[self.offsets[l] as usize..self.offsets[l + 1] as usize]
    }

    /// Appends the images particle `i` (with fluid `neighbours`) sees and returns
    /// their share; faces farther than the support give none.
    #[inline(always)]
    pub fn gather(&mut self, k: &Consts<R>, pos: &[Vec3<R>], i: usize, neighbours: &[u32]) -> Share<R> {
        let xi = pos[i];
        let c = &k.container;
        let (rel, half, centre) = ((xi - c.centre).to_array(), c.half.to_array(), c.centre.to_array());
        let mut faces = [R::zero(); 3];
        let mut near = 0u8;
        for a in 0..c.dim as usize {
            let side = if rel[a] < R::zero() { -half[a] } else { half[a] };
            faces[a] = centre[a] + side;
            if half[a] - rel[a].abs() < k.kernels.support {
                near |= 1 << a;
            }
        }
        let mut share = Share { density: R::zero(), sum: Vec3::zero(), sum2: R::zero() };
        let tiny = k.kernels.h * R::c(1e-6);
        for mask in (1..8u8).filter(|m| m & !near == 0) {
            for j in std::iter::once(i as u32).chain(neighbours.iter().copied()) {
                let d = xi - reflect(pos[j as usize], mask, &faces);
                let r2 = d.norm2();
                if r2 >= k.support2 {
                    continue;
                }
                share.density = share.density + k.mass * k.kernels.density(r2);
                let r = r2.sqrt();
                if r > tiny {
                    let grad = k.kernels.grad(d, r) * k.mass;
                    share.sum += grad;
                    share.sum2 = share.sum2 + grad.norm2();
                    self.list.push(Ghost { j, mask, r, grad });
                }
            }
        }
        share
    }
}

/// x mirrored across the faces in `mask`.
fn reflect<R: Real>(x: Vec3<R>, mask: u8, faces: &[R; 3]) -> Vec3<R> {
    let mut a = x.to_array();
    for (k, v) in a.iter_mut().enumerate() {
        if mask & (1 << k) != 0 {
            *v = faces[k] + faces[k] - *v;
        }
    }
    Vec3::from_array(a)
}

/// An image's velocity: the normal components across the faces in `mask` reversed.
#[inline]
pub fn reflect_velocity<R: Real>(v: Vec3<R>, mask: u8) -> Vec3<R> {
    let mut a = v.to_array();
    for (k, c) in a.iter_mut().enumerate() {
        if mask & (1 << k) != 0 {
            *c = -*c;
        }
    }
    Vec3::from_array(a)
}
