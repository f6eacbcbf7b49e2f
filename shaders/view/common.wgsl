// The viewer's shared uniform and colour ramps (src/view/render/mod.rs, src/view/colour.rs).

struct Globals {
    view_proj: mat4x4<f32>,
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    // The box's turn about Z through its centre (docs/viewer.md).
    model: mat4x4<f32>,
    // View-space direction towards the light; w = ambient.
    light: vec4<f32>,
    // Colour range min, max; quantity (0 none, 1 speed, 2 density, 3 pressure); radius.
    ramp: vec4<f32>,
    // The colour of quantity "none"; w = 1 for flat discs (2D).
    fluid: vec4<f32>,
    // Glass tint (rgb) and its base opacity.
    glass: vec4<f32>,
    // Outline colour and opacity.
    outline: vec4<f32>,
    // Ramp id (0 heat, 1 cyan) of the particles; splat mode (0 opaque, 1 diffuse); unused.
    modes: vec4<u32>,
}

@group(0) @binding(0) var<uniform> g: Globals;

// Equal to src/view/colour.rs.
const HEAT = array<vec3<f32>, 5>(
    vec3<f32>(0.02, 0.03, 0.35), vec3<f32>(0.05, 0.3, 0.95), vec3<f32>(0.1, 0.85, 0.9),
    vec3<f32>(0.95, 0.85, 0.1), vec3<f32>(0.9, 0.1, 0.05));
const CYAN = array<vec3<f32>, 5>(
    vec3<f32>(0.0, 0.02, 0.12), vec3<f32>(0.0, 0.15, 0.45), vec3<f32>(0.0, 0.55, 0.75),
    vec3<f32>(0.2, 0.9, 0.95), vec3<f32>(0.9, 1.0, 1.0));

fn ramp(id: u32, t: f32) -> vec3<f32> {
    let x = clamp(t, 0.0, 1.0) * 4.0;
    let k = min(u32(floor(x)), 3u);
    let f = x - f32(k);
    // A function-local copy: naga indexes a const array only by constants.
    var stops = HEAT;
    if id == 1u {
        stops = CYAN;
    }
    return mix(stops[k], stops[k + 1u], f);
}

fn unit(v: f32, lo: f32, hi: f32) -> f32 {
    return (v - lo) / max(hi - lo, 1e-20);
}
