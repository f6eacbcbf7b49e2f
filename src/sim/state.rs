//! A snapshot of the particles, in particle-id order, as written to files and compared
//! between backends.

/// One stored state. Velocities are the leapfrog's half-step velocities v(t − dt/2);
/// density and pressure are from the last density pass (at the step's start).
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    pub dim: u32,
    /// Simulated time, s.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    pub pos: Vec<[f32; 3]>,
    pub vel: Vec<[f32; 3]>,
    pub density: Vec<f32>,
    pub pressure: Vec<f32>,
}

impl State {
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
}
