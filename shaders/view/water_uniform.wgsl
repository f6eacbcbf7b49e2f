// The water passes' uniform (src/view/render/water/mod.rs `WaterUniform`).

struct Water {
    inv_view: mat4x4<f32>,
    // Width and height in pixels; thickness per unit of splat weight, m; the refraction's
    // offset, a fraction of the picture.
    screen: vec4<f32>,
    // The filter's σ in particle radii, its most taps each side, its range and the clamp
    // of samples behind the range, both in particle radii.
    blur: vec4<f32>,
    // Absorption per m (rgb).
    absorb: vec4<f32>,
    // The colour of light scattered back from deep water (rgb).
    deep: vec4<f32>,
    // The splats: particles; the thickness grid's width and height (half the picture's,
    // rounded up); unused.
    splat: vec4<u32>,
}

// Splat weights are summed in fixed point, 1/THICK_UNIT of a weight.
const THICK_UNIT: f32 = 4096.0;
