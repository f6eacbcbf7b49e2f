// Stage `environment` of the incompressible solver (twin: src/sim/timeline.rs,
// `Schedule::at` then `Overrides::apply`): the timeline's values at the time on the
// GPU's clock, written into the step's entry that its passes read (forces, the
// container's friction, health), so that no step's gravity, box angle or central force
// comes from the CPU's estimate of when the step starts (docs/model.md).

struct TimelineHead {
    gravity_n: u32,
    angle_n: u32,
    central_n: u32,
    // The viewer's overrides: gravity and the central force as the timeline says (1) or
    // none (0), and degrees added to the box's angle.
    gravity_on: u32,
    central_on: u32,
    turn_deg: f32,
}

@group(0) @binding(0) var<uniform> head: TimelineHead;
// Gravity's keyframes (t, g), then the box angle's (t, degrees), then two per central
// force: (start, end, F/m, radius) and (centre, friction).
@group(0) @binding(1) var<storage, read> frames: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> control: Control;
@group(0) @binding(3) var<storage, read_write> entry: Step;

// Linear interpolation in the keyframes [first, first + n), sorted by time; held
// outside them; at a time shared by two keyframes the later one wins.
fn interpolate(first: u32, n: u32, t: f32) -> f32 {
    var after = 0u;
    while after < n && frames[first + after].x <= t {
        after++;
    }
    if after == 0u {
        return frames[first].y;
    }
    if after == n {
        return frames[first + n - 1u].y;
    }
    let a = frames[first + after - 1u];
    let b = frames[first + after];
    return a.y + (b.y - a.y) * (t - a.x) / (b.x - a.x);
}

@compute @workgroup_size(1)
fn environment() {
    let t = control.time_hi + control.time_lo;
    var g = interpolate(0u, head.gravity_n, t);
    entry.central = vec4<f32>(0.0);
    entry.central_accel = 0.0;
    entry.friction_keep = 0.0;
    entry.central_on = 0u;
    entry.friction_on = 0u;
    let base = head.gravity_n + head.angle_n;
    for (var c = 0u; c < head.central_n; c++) {
        let a = frames[base + 2u * c];
        let b = frames[base + 2u * c + 1u];
        if a.x <= t && t < a.y {
            // While the timeline's central force is on, gravity is off, overridden or not.
            g = 0.0;
            if head.central_on != 0u {
                entry.central = vec4<f32>(b.xyz, a.w);
                entry.central_accel = a.z;
                entry.central_on = 1u;
                entry.friction_on = u32(b.w > 0.0);
                entry.friction_keep = 1.0 - b.w;
            }
            break;
        }
    }
    g = select(0.0, g, head.gravity_on != 0u);
    // World gravity (0, −g) seen from a box turned by θ about Z: rotated by −θ.
    let th = radians(interpolate(head.gravity_n, head.angle_n, t) + head.turn_deg);
    entry.gravity = vec4<f32>(-g * sin(th), -g * cos(th), 0.0, entry.gravity.w);
}
