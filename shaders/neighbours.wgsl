// The candidate rows of a particle (or of any point: the surface fields and the sensor
// use them too) and its neighbour list, shared by `density` (which records the list)
// and `forces` (which walks it). The stage declares `start`, the cell starts.
// docs/gpu.md, neighbour lists.

// u32 slots per particle for its neighbours, NEIGHBOUR_SLOTS / 2 in each of two buffers (so that
// each fits one storage binding); 0: no lists, forces scans the cells. A list is words
// (s, bits): neighbour s + b for each set bit b, in cell order; a particle with more than
// NEIGHBOUR_SLOTS / 2 words keeps only its counts, and forces scans the cells for it.
override NEIGHBOUR_SLOTS: u32 = 0u;

// Words of a list in each buffer.
fn list_half() -> u32 {
    return NEIGHBOUR_SLOTS / 4u;
}

// A particle's neighbour count (bits 0–15) and its list's words (16–31), as
// nbr_count holds them.
fn list_counts(count: u32, words: u32) -> u32 {
    return min(count, 0xffffu) | (min(words, 0xffffu) << 16u);
}

// Whether the list of a particle with these counts holds its neighbours.
fn list_fits(c: u32) -> bool {
    return (c >> 16u) <= 2u * list_half();
}

// The squared gaps from p to the slabs of cells n along each axis.
fn slab_gap2(sim: Sim, p: vec3<f32>, n: vec3<u32>) -> vec3<f32> {
    let a = sim.origin.xyz + vec3<f32>(n) * sim.origin.w;
    let g = max(max(a - p, p - (a + sim.origin.w)), vec3<f32>(0.0));
    return g * g;
}

// The 3 × 3 (× 3) cells around particle xi's cell c, as (y, z) rows of sorted indices,
// clipped to the support sphere as src/sim/cpu/grid.rs `for_each_neighbour_run` clips
// them: rows, and the end cells of rows, wholly beyond the support are left out.
struct Rows {
    lo: vec3<u32>,
    hi: vec3<u32>,
    c: vec3<u32>,
    // Gaps to the low, own and high cells along each axis.
    glo: vec3<f32>,
    gc: vec3<f32>,
    ghi: vec3<f32>,
    reach2: f32,
}

fn rows_of(sim: Sim, xi: vec3<f32>, c: vec3<u32>) -> Rows {
    let lo = max(c, vec3<u32>(1u)) - vec3<u32>(1u);
    let hi = min(c + vec3<u32>(1u), sim.dims.xyz - vec3<u32>(1u));
    // A hair over the support, so rounding never drops a true neighbour.
    let reach2 = sim.origin.w * sim.origin.w * (1.0 + 1e-6);
    return Rows(lo, hi, c, slab_gap2(sim, xi, lo), slab_gap2(sim, xi, c), slab_gap2(sim, xi, hi), reach2);
}

// The squared gap along one axis to cell n, which is lo, c or hi.
fn axis_gap2(r: Rows, k: u32, n: u32) -> f32 {
    if n == r.lo[k] {
        return r.glo[k];
    }
    return select(r.ghi[k], r.gc[k], n == r.c[k]);
}

// Sorted indices [first, last) of row (y, z); empty when it lies beyond the support.
fn row_range(sim: Sim, r: Rows, y: u32, z: u32) -> vec2<u32> {
    let gyz = axis_gap2(r, 2u, z) + axis_gap2(r, 1u, y);
    if gyz >= r.reach2 {
        return vec2<u32>(0u);
    }
    let x0 = select(r.c.x, r.lo.x, gyz + r.glo.x < r.reach2);
    let x1 = select(r.c.x, r.hi.x, gyz + r.ghi.x < r.reach2);
    return vec2<u32>(start[cell_linear(sim, vec3<u32>(x0, y, z))], start[cell_linear(sim, vec3<u32>(x1, y, z)) + 1u]);
}
