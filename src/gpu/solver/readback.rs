//! Reading the solver's buffers back (the verify command, the parity and neighbour
//! tests): the fields by particle id, the sorted grid and the neighbour lists' counts.

use super::{Fields, GpuSolver, SortedGrid};
use crate::gpu::context::{GpuError, blocking};

impl GpuSolver {
    async fn read_vec4(&self, buf: &wgpu::Buffer) -> Result<Vec<[f32; 3]>, GpuError> {
        let n = u64::from(self.buffers.n);
        let raw = self.ctx.read_async(buf, 0, 16 * n).await?;
        Ok(bytemuck::cast_slice::<u8, [f32; 4]>(&raw).iter().map(|v| [v[0], v[1], v[2]]).collect())
    }

    async fn read_words<T: bytemuck::Pod>(&self, buf: &wgpu::Buffer, n: u64) -> Result<Vec<T>, GpuError> {
        let raw = self.ctx.read_async(buf, 0, 4 * n).await?;
        Ok(bytemuck::cast_slice(&raw).to_vec())
    }

    /// Positions, velocities, densities, pressures and accelerations, by id. Density,
    /// pressure and acceleration are those of the last step (computed at its start).
    pub fn fields(&self) -> Result<Fields, GpuError> {
        blocking(self.fields_async())
    }

    /// [`Self::fields`], its readbacks awaited.
    pub async fn fields_async(&self) -> Result<Fields, GpuError> {
        let n = u64::from(self.buffers.n);
        if n == 0 {
            return Ok(Fields::default());
        }
        let b = &self.buffers;
        let id: Vec<u32> = self.read_words(&b.id, n).await?;
        let (pos, vel, acc) =
            (self.read_vec4(&b.pos).await?, self.read_vec4(&b.vel).await?, self.read_vec4(&b.accel).await?);
        let (rho, p): (Vec<f32>, Vec<f32>) =
            (self.read_words(&b.density, n).await?, self.read_words(&b.pressure, n).await?);
        let len = n as usize;
        let mut f = Fields {
            pos: vec![[0.0; 3]; len],
            vel: vec![[0.0; 3]; len],
            density: vec![0.0; len],
            pressure: vec![0.0; len],
            accel: vec![[0.0; 3]; len],
        };
        for (i, &k) in id.iter().enumerate() {
            let k = k as usize;
            if k >= len {
                return Err(GpuError::Wgpu(format!("particle id {k} out of range")));
            }
            f.pos[k] = pos[i];
            f.vel[k] = vel[i];
            f.density[k] = rho[i];
            f.pressure[k] = p[i];
            f.accel[k] = acc[i];
        }
        Ok(f)
    }

    /// Neighbour-list slots per particle (0: `forces` scans the cells).
    pub fn neighbour_slots(&self) -> u32 {
        self.buffers.slots
    }

    /// Each sorted particle's neighbour count from the last step's `density`; empty
    /// without lists.
    pub fn neighbour_counts(&self) -> Result<Vec<u32>, GpuError> {
        Ok(self.list_counts()?.iter().map(|&c| c & 0xffff).collect())
    }

    /// Each sorted particle's list words (s, bits) from the last step's `density`
    /// (above half the slots: its list overflowed, and `forces` scanned the cells for
    /// it); empty without lists.
    pub fn neighbour_words(&self) -> Result<Vec<u32>, GpuError> {
        Ok(self.list_counts()?.iter().map(|&c| c >> 16).collect())
    }

    /// Neighbour and word counts as `density` packs them (shaders/neighbours.wgsl).
    fn list_counts(&self) -> Result<Vec<u32>, GpuError> {
        if self.buffers.slots == 0 {
            return Ok(Vec::new());
        }
        blocking(self.read_words(&self.buffers.nbr_count, u64::from(self.buffers.n)))
    }

    /// The u32 entries the last step's `density` wrote into the neighbour lists (two
    /// per word, at most the slots per particle; 0 without lists).
    pub fn neighbour_entries(&self) -> Result<u64, GpuError> {
        let slots = self.buffers.slots;
        Ok(self.neighbour_words()?.iter().map(|&w| u64::from((2 * w).min(slots))).sum())
    }

    /// The sorted grid of the last step.
    pub fn sorted_grid(&self) -> Result<SortedGrid, GpuError> {
        let b = &self.buffers;
        let n = u64::from(b.n);
        Ok(SortedGrid {
            cell_start: blocking(self.read_words(&b.count, u64::from(b.cells) + 1))?,
            cell_of: blocking(self.read_words(&b.cell_s, n))?,
            id: blocking(self.read_words(&b.id_s, n))?,
            pos: blocking(self.read_vec4(&b.pos_s))?,
        })
    }
}
