// The sensor slice (src/view/render/sensor.rs): k × k cells over the container, each
// corner coloured through a ramp from its sample's scalar and interpolated across the
// cell; in vector mode, an arrow per corner from its sample's velocity in the slice.

struct Sensor {
    lo: vec4<f32>,
    hi: vec4<f32>,
    // axis (0 X, 1 Y, 2 Z), k, ramp id, corner stride of the arrows
    mode: vec4<u32>,
    // offset along the axis, range min, range max, arrow length per m/s
    values: vec4<f32>,
}

@group(1) @binding(0) var<storage, read> samples: array<vec4<f32>>;
@group(1) @binding(1) var<uniform> sensor: Sensor;

// (u, v, normal) axes: X → (Y, Z), Y → (Z, X), Z → (X, Y).
fn axes(axis: u32) -> vec3<u32> {
    return vec3<u32>((axis + 1u) % 3u, (axis + 2u) % 3u, axis);
}

fn corner_pos(i: u32, j: u32) -> vec3<f32> {
    let k = f32(sensor.mode.y);
    let ax = axes(sensor.mode.x);
    var p = vec3<f32>(0.0);
    p[ax.x] = mix(sensor.lo[ax.x], sensor.hi[ax.x], f32(i) / k);
    p[ax.y] = mix(sensor.lo[ax.y], sensor.hi[ax.y], f32(j) / k);
    p[ax.z] = sensor.values.x;
    return p;
}

struct QOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) colour: vec3<f32>,
}

@vertex
fn quad_vs(@builtin(vertex_index) v: u32) -> QOut {
    let k = sensor.mode.y;
    let cell = v / 6u;
    var corner = array<vec2<u32>, 6>(vec2<u32>(0u, 0u), vec2<u32>(1u, 0u), vec2<u32>(1u, 1u),
                                     vec2<u32>(0u, 0u), vec2<u32>(1u, 1u), vec2<u32>(0u, 1u));
    let c = corner[v % 6u];
    let i = cell % k + c.x;
    let j = cell / k + c.y;
    let s = samples[j * (k + 1u) + i];
    var out: QOut;
    out.clip = g.view_proj * (g.model * vec4<f32>(corner_pos(i, j), 1.0));
    out.colour = ramp(sensor.mode.z, unit(s.x, sensor.values.y, sensor.values.z));
    return out;
}

@fragment
fn quad_fs(in: QOut) -> @location(0) vec4<f32> {
    return vec4<f32>(in.colour, 0.9);
}

@vertex
fn arrow_vs(@builtin(vertex_index) v: u32) -> QOut {
    let k = sensor.mode.y;
    let stride = max(sensor.mode.w, 1u);
    let per_row = k / stride + 1u;
    let a = v / 6u;
    let i = (a % per_row) * stride;
    let j = (a / per_row) * stride;
    let s = samples[j * (k + 1u) + i];
    let ax = axes(sensor.mode.x);
    // The velocity's components in the slice.
    let vel = s.yzw;
    var d = vec3<f32>(0.0);
    d[ax.x] = vel[ax.x] * sensor.values.w;
    d[ax.y] = vel[ax.y] * sensor.values.w;
    let base = corner_pos(i, j);
    let tip = base + d;
    // Two head strokes, a quarter of the shaft long, at ±30° about the plane's normal.
    var side = vec3<f32>(0.0);
    side[ax.x] = -d[ax.y];
    side[ax.y] = d[ax.x];
    let part = v % 6u;
    var p = base;
    if part == 1u || part == 2u || part == 4u {
        p = tip;
    } else if part == 3u {
        p = tip - 0.25 * d + 0.15 * side;
    } else if part == 5u {
        p = tip - 0.25 * d - 0.15 * side;
    }
    var out: QOut;
    out.clip = g.view_proj * (g.model * vec4<f32>(p, 1.0));
    out.colour = ramp(sensor.mode.z, unit(s.x, sensor.values.y, sensor.values.z));
    return out;
}

@fragment
fn arrow_fs(in: QOut) -> @location(0) vec4<f32> {
    return vec4<f32>(in.colour, 1.0);
}
