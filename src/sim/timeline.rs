//! The scene's timeline sampled at a time: gravity in the box's frame, the box's
//! angle, and the central force when it is on (docs/model.md, central force and box rotation).

use crate::scene;

/// A central force interval, resolved to an acceleration (the scene's
/// [`scene::CentralForce`] divided by the particle mass).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CentralPull {
    pub start: f64,
    pub end: f64,
    /// F/m, m/s².
    pub accel: f64,
    pub radius: f64,
    pub centre: [f64; 3],
    pub friction: f64,
}

/// Everything that varies with time, in the box's frame: the scene's
/// [`scene::Timeline`] resolved for the solvers.
#[derive(Clone, Debug)]
pub struct Schedule {
    gravity: Vec<[f64; 2]>,
    angle: Vec<[f64; 2]>,
    central: Vec<CentralPull>,
}

/// The timeline's values at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Environment {
    /// Gravity in the box's frame, m/s².
    pub gravity: [f64; 3],
    /// The box's angle about Z, degrees (the viewer turns the scene by this much).
    pub angle_deg: f64,
    /// The central force, when on (gravity is then off).
    pub central: Option<CentralPull>,
}

/// Linear interpolation in keyframes sorted by time; held outside them. At a time
/// shared by two keyframes (a jump) the later one wins.
pub fn interpolate(frames: &[[f64; 2]], t: f64) -> f64 {
    let after = frames.partition_point(|k| k[0] <= t);
    match after {
        0 => frames[0][1],
        n if n == frames.len() => frames[n - 1][1],
        n => {
            let ([t0, v0], [t1, v1]) = (frames[n - 1], frames[n]);
            v0 + (v1 - v0) * (t - t0) / (t1 - t0)
        }
    }
}

impl Schedule {
    pub fn new(t: &scene::Timeline, mass: f64) -> Self {
        let central = t
            .central_force
            .iter()
            .map(|c| CentralPull {
                start: c.start,
                end: c.end,
                accel: c.force / mass,
                radius: c.radius,
                centre: [c.centre[0], c.centre[1], c.centre.get(2).copied().unwrap_or(0.0)],
                friction: c.friction,
            })
            .collect();
        // Validation made every keyframe two numbers.
        let pairs = |k: &[Vec<f64>]| k.iter().map(|f| [f[0], f[1]]).collect();
        Self { gravity: pairs(&t.gravity), angle: pairs(&t.box_angle), central }
    }

    pub fn at(&self, t: f64) -> Environment {
        let angle_deg = interpolate(&self.angle, t);
        let central = self.central.iter().copied().find(|c| c.start <= t && t < c.end);
        let g = if central.is_some() { 0.0 } else { interpolate(&self.gravity, t) };
        // World gravity (0, −g) seen from a box turned by θ about Z: rotate by −θ.
        let th = angle_deg.to_radians();
        Environment { gravity: [-g * th.sin(), -g * th.cos(), 0.0], angle_deg, central }
    }

    /// The gravity and box-angle keyframes, `[time, value]`.
    pub fn keyframes(&self) -> (&[[f64; 2]], &[[f64; 2]]) {
        (&self.gravity, &self.angle)
    }

    /// The central force intervals.
    pub fn central_forces(&self) -> &[CentralPull] {
        &self.central
    }

    /// The first time after `t` at which the timeline turns a corner: a gravity or
    /// box-angle keyframe, or a central force's start or end. An incompressible step,
    /// whose length varies, is shortened to land on it (docs/model.md, incompressible
    /// solver), so that no step straddles one. One within a nanosecond of `t` (a clock
    /// read back from two f32s after landing on it) is passed.
    pub fn next_change(&self, t: f64) -> Option<f64> {
        let after = t + 1e-9 * t.abs().max(1.0);
        let frames = self.gravity.iter().chain(&self.angle).map(|k| k[0]);
        let intervals = self.central.iter().flat_map(|c| [c.start, c.end]);
        frames.chain(intervals).filter(|&c| c > after && c.is_finite()).min_by(f64::total_cmp)
    }
}

/// Live changes to the timeline (the viewer's toggles and its turn of the box).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Overrides {
    /// Gravity as the timeline says (true) or none.
    pub gravity: bool,
    /// The central force as the timeline says (true) or none.
    pub central: bool,
    /// Degrees added to the timeline's box angle.
    pub turn_deg: f64,
}

impl Default for Overrides {
    fn default() -> Self {
        Self { gravity: true, central: true, turn_deg: 0.0 }
    }
}

impl Overrides {
    /// The environment with these changes: the extra turn rotates gravity in the box's
    /// frame like the timeline's own angle does (by −turn, so an upward gravity, a
    /// negative keyframe, stays upward; no turn leaves it as it was).
    pub fn apply(&self, mut env: Environment) -> Environment {
        if !self.central {
            env.central = None;
        }
        env.angle_deg += self.turn_deg;
        let (s, c) = self.turn_deg.to_radians().sin_cos();
        let [x, y, z] = env.gravity;
        env.gravity = if self.gravity { [x * c + y * s, y * c - x * s, z] } else { [0.0; 3] };
        env
    }
}
