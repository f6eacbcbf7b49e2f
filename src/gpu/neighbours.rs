//! The neighbour lists `density` records for `forces` (shaders/neighbours.wgsl): how
//! many slots per particle, and whether the list buffer fits the device (docs/gpu.md,
//! neighbour lists).

use super::context::Context;
use crate::sim::params::Params;

/// Slots per particle beyond which the list is not worth its memory; `forces` scans.
pub const MAX_SLOTS: u32 = 256;

/// Slots per particle for a scene: 1.5 × the particles at rest density within the
/// support (a sphere, or a disc in 2D, of the support over the lattice spacing),
/// rounded up to a multiple of 8. Compressed regions go past it only by the headroom;
/// a particle that does falls back to the cell scan, so nothing is lost.
pub fn slots(p: &Params) -> u32 {
    let q = p.support / p.spacing;
    let rest = if p.dim == 3 { 4.0 / 3.0 * std::f64::consts::PI * q * q * q } else { std::f64::consts::PI * q * q };
    let s = (1.5 * rest).ceil().min(f64::from(u32::MAX)) as u32;
    s.div_ceil(8) * 8
}

/// Bytes of each half of the lists of `n` particles with `slots` (even) each: the
/// slots are split over two buffers, so that each fits one storage binding at twice
/// the particles (1 M particles on lavapipe's 128 MiB).
pub fn half_bytes(n: u32, slots: u32) -> u64 {
    4 * u64::from(n.max(1)) * u64::from((slots / 2).max(1))
}

/// The slots the solver uses: `slots(p)`, or 0 (the cell scan) when that is above
/// MAX_SLOTS or the halves of the lists of `n` particles do not fit one storage binding each.
pub fn choose(ctx: &Context, p: &Params, n: u32) -> u32 {
    let s = slots(p);
    if s == 0 || s > MAX_SLOTS || ctx.check_storage("neighbour lists", half_bytes(n, s)).is_err() {
        return 0;
    }
    s
}
