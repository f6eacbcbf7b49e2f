//! Colour ramps: the renderer's WGSL `ramp` (shaders/view/common.wgsl) and its CPU
//! twin, which draws the legends and which the tests compare rendered pixels with.

/// Which ramp maps a quantity to a colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Ramp {
    /// Dark blue, blue, cyan, yellow, red.
    #[default]
    Heat,
    /// Dark blue through cyan to white: the sensor's default (docs/viewer.md).
    Cyan,
}

impl Ramp {
    /// The id the shader switches on.
    pub fn id(self) -> u32 {
        match self {
            Ramp::Heat => 0,
            Ramp::Cyan => 1,
        }
    }

    fn stops(self) -> &'static [[f32; 3]] {
        match self {
            Ramp::Heat => &HEAT,
            Ramp::Cyan => &CYAN,
        }
    }

    /// Linear RGB at t ∈ [0, 1] (clamped): piecewise linear between equally spaced stops.
    pub fn at(self, t: f32) -> [f32; 3] {
        let stops = self.stops();
        let x = t.clamp(0.0, 1.0) * (stops.len() - 1) as f32;
        let k = (x.floor() as usize).min(stops.len() - 2);
        let f = x - k as f32;
        let (a, b) = (stops[k], stops[k + 1]);
        [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f]
    }
}

/// Kept equal to `HEAT` and `CYAN` in shaders/view/common.wgsl.
const HEAT: [[f32; 3]; 5] =
    [[0.02, 0.03, 0.35], [0.05, 0.3, 0.95], [0.1, 0.85, 0.9], [0.95, 0.85, 0.1], [0.9, 0.1, 0.05]];
const CYAN: [[f32; 3]; 5] =
    [[0.0, 0.02, 0.12], [0.0, 0.15, 0.45], [0.0, 0.55, 0.75], [0.2, 0.9, 0.95], [0.9, 1.0, 1.0]];

/// The particle colour when no quantity is chosen (linear RGB), and the background.
pub const WATER: [f32; 3] = [0.06, 0.32, 0.85];
pub const BACKGROUND: [f32; 3] = [0.012, 0.014, 0.02];

/// Linear to sRGB-encoded 8-bit, as the sRGB render targets store it.
pub fn to_srgb8(c: [f32; 3]) -> [u8; 3] {
    let enc = |x: f32| {
        let x = x.clamp(0.0, 1.0);
        let s = if x <= 0.003_130_8 { 12.92 * x } else { 1.055 * x.powf(1.0 / 2.4) - 0.055 };
        (s * 255.0).round() as u8
    };
    [enc(c[0]), enc(c[1]), enc(c[2])]
}
