//! The benchmark scenes: a block of water at a chosen particle count, and the same
//! block with a dormant central-force phase (it never switches on while timed), so
//! the two differ only by the code the plan compiles in.

use crate::scene::{CentralForce, Scene, SceneError};
use crate::sim::plan::GpuPass;

const BLOCK: &str = include_str!("scenes/bench-block.toml");

/// The block with about `n` particles: spacing from the block's volume, h = 2 ×
/// spacing, dt = 0.2 h / 20 m/s.
pub fn block(n: u64) -> Result<Scene, SceneError> {
    let mut s = Scene::parse(BLOCK, "<bench block>")?;
    let volume = 0.9 * 0.4 * 0.9;
    let spacing = (volume / n.max(1) as f64).cbrt();
    s.fluid.spacing = spacing;
    s.sph.h = 2.0 * spacing;
    s.dt = 0.2 * s.sph.h / 20.0;
    s.title = format!("bench block {n}");
    s.validated(&format!("bench block of {n} particles"))
}

/// The block with a central-force phase far beyond the timed steps.
pub fn block_with_dormant_central_force(n: u64) -> Result<Scene, SceneError> {
    let mut s = block(n)?;
    s.timeline.central_force = vec![CentralForce {
        start: 1e6,
        end: 2e6,
        force: 1.0,
        radius: 2.0,
        centre: vec![0.5, 0.5, 0.5],
        friction: 0.001,
    }];
    s.validated("bench block with a dormant central force")
}

/// Bytes a GPU pass must move at least, for `n` particles and `cells` grid cells, with
/// `listed` neighbour-list u32 entries in all (two per word; 0 without lists; src/gpu/neighbours.rs):
/// every buffer it reads or writes, once (neighbour reads assumed served from cache).
/// Divided by a pass's time and the device's bandwidth, this is how close the pass is
/// to its memory-bound limit — an upper bound on its efficiency.
pub fn compulsory_bytes(pass: GpuPass, n: u64, cells: u64, listed: u64) -> u64 {
    let (vec4, word) = (16 * n, 4 * n);
    let starts = 4 * (cells + 1);
    // The list entries and the count per particle.
    let lists = if listed > 0 { 4 * listed + word } else { 0 };
    match pass {
        // Read pos; write cell and rank; count per cell.
        GpuPass::Grid => vec4 + 2 * word + starts,
        // Read and write the counts (a multi-level scan touches them about twice).
        GpuPass::PrefixSum => 2 * 2 * starts,
        // Read cell, rank, pos, vel, id and the starts; write the four sorted arrays.
        GpuPass::Scatter => 3 * word + 2 * vec4 + starts + (2 * vec4 + 2 * word),
        // Read sorted pos, vel and cell and the starts; write density, pressure, the
        // packed (position, pressure term) and (velocity, density), and the lists.
        GpuPass::Density => 2 * vec4 + word + starts + 2 * word + 2 * vec4 + lists,
        // Read the two packed vec4s and the lists (without lists: cell and the starts);
        // write accel.
        GpuPass::Forces if listed > 0 => 2 * vec4 + lists + vec4,
        GpuPass::Forces => 2 * vec4 + word + starts + vec4,
        // Read pos, vel, id, accel; write pos, vel, id.
        GpuPass::Integrate => 3 * vec4 + word + 2 * vec4 + word,
        // Read the packed position, the starts and cell, density; write density, the
        // packed density and α.
        GpuPass::Factor => vec4 + starts + 2 * word + 2 * word + vec4,
        // Per round at least: read the velocities, α and the stiffness; write the
        // source, the stiffness and the velocities (counted once: the rounds vary).
        GpuPass::Divergence | GpuPass::Pressure => vec4 + starts + word + 4 * word + 2 * vec4 + 2 * word,
        // Read the packed velocity and accel.
        GpuPass::TimeStep => 2 * vec4,
        // Read and write the packed velocity; read accel.
        GpuPass::Predict => 3 * vec4,
        // Read the packed position and velocity, id; write pos, vel, id.
        GpuPass::Advect => 2 * vec4 + word + 2 * vec4 + word,
    }
}

/// The device's copy bandwidth, bytes/s: one large buffer-to-buffer copy timed from
/// submission to completion (read and write both count), the best of a few.
pub fn copy_bandwidth(ctx: &crate::gpu::Context) -> Result<f64, crate::gpu::context::GpuError> {
    let size = (64u64 << 20).min(ctx.device.limits().max_buffer_size / 2);
    let buffer = |label| {
        ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage: wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    };
    let (src, dst) = (buffer("bandwidth source"), buffer("bandwidth destination"));
    let mut best = f64::INFINITY;
    for _ in 0..4 {
        let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("bandwidth") });
        enc.copy_buffer_to_buffer(&src, 0, &dst, 0, size);
        let start = std::time::Instant::now();
        ctx.queue.submit([enc.finish()]);
        ctx.wait()?;
        best = best.min(start.elapsed().as_secs_f64());
    }
    Ok(2.0 * size as f64 / best)
}

/// Nominal peak memory bandwidth, bytes/s, of a few cards recognised by the adapter's
/// name (vendors' data sheets), with the name it was matched as. Beside the measured
/// copy bandwidth it says how far a pass is from the memory system's physical limit.
pub fn nominal_bandwidth(adapter: &str) -> Option<(f64, &'static str)> {
    // Most specific first: "H100 PCIe" must not match as the SXM part.
    const CARDS: &[(&[&str], f64, &str)] = &[
        (&["H200"], 4.8e12, "H200 (HBM3e)"),
        (&["H100", "PCIE"], 2.0e12, "H100 PCIe (HBM2e)"),
        (&["H100", "NVL"], 3.9e12, "H100 NVL (HBM3)"),
        (&["H100"], 3.35e12, "H100 SXM (HBM3)"),
        (&["A100", "80GB"], 2.039e12, "A100 80 GB (HBM2e)"),
        (&["A100"], 1.555e12, "A100 40 GB (HBM2)"),
        (&["RTX 4090"], 1.008e12, "RTX 4090 (GDDR6X)"),
    ];
    let name = adapter.to_uppercase();
    CARDS.iter().find(|(keys, _, _)| keys.iter().all(|k| name.contains(k))).map(|&(_, bw, label)| (bw, label))
}

/// The compulsory bytes of a whole step: the sum over its passes.
pub fn step_bytes(passes: impl IntoIterator<Item = GpuPass>, n: u64, cells: u64, listed: u64) -> u64 {
    passes.into_iter().map(|p| compulsory_bytes(p, n, cells, listed)).sum()
}
