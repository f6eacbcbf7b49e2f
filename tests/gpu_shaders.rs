//! Every WGSL file parses and validates with naga (no GPU needed), in 2D and 3D and
//! for every specialisation (neighbour lists on and off), and the Rust uniform structs
//! match naga's layouts.

use sphview::gpu::shareable::{Mat4x4, Vec4, storage_bytes, uniform_bytes};
use sphview::gpu::{SHADERS, Specialisation};
use sphview::scene::KernelSet;
use sphview::sim::plan::{Features, ViscosityTerm};
use wgpu::naga;

fn module(text: &str, name: &str) -> naga::Module {
    match naga::front::wgsl::parse_str(text) {
        Ok(m) => m,
        Err(e) => panic!("{name}: {}", e.emit_to_string(text)),
    }
}

fn validate(m: &naga::Module, name: &str) -> naga::valid::ModuleInfo {
    let mut v = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all());
    match v.validate(m) {
        Ok(info) => info,
        Err(e) => panic!("{name}: {e:?}"),
    }
}

/// Every specialisation a scene can ask for (the plan's features as overrides).
fn specialisations() -> Vec<Specialisation> {
    let mut out = Vec::new();
    for dim in [2, 3] {
        for kernel in [KernelSet::Muller, KernelSet::Bspline] {
            for viscosity in [ViscosityTerm::None, ViscosityTerm::Laplacian, ViscosityTerm::Monaghan] {
                for tait in [false, true] {
                    for central_force in [false, true] {
                        for friction in [false, true] {
                            for (symmetric_pressure, wall_density) in
                                [(false, false), (false, true), (true, false), (true, true)]
                            {
                                for neighbour_slots in [0, 56] {
                                    let features = Features {
                                        dim,
                                        kernel,
                                        viscosity,
                                        tait,
                                        central_force,
                                        friction,
                                        v_max: false,
                                        symmetric_pressure,
                                        wall_density,
                                    };
                                    out.push(Specialisation { features, neighbour_slots });
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    out
}

#[test]
fn every_shader_parses_and_validates_for_every_specialisation() {
    for src in SHADERS {
        let text = src.text();
        let m = module(&text, src.name);
        let info = validate(&m, src.name);
        for spec in specialisations() {
            let consts: naga::back::PipelineConstants =
                spec.constants(&text).into_iter().map(|(n, v)| (n.to_string(), v)).collect();
            if let Err(e) = naga::back::pipeline_constants::process_overrides(&m, &info, None, &consts) {
                panic!("{} with {consts:?}: {e:?}", src.name);
            }
        }
    }
}

/// A struct's members as naga lays them out: (name, offset, size), and its size.
fn struct_layout(m: &naga::Module, name: &str) -> (u32, Vec<(String, u32, u32)>) {
    let mut layouter = naga::proc::Layouter::default();
    if let Err(e) = layouter.update(m.to_ctx()) {
        panic!("layout of {name}: {e:?}");
    }
    for (_, ty) in m.types.iter() {
        if ty.name.as_deref() == Some(name)
            && let naga::TypeInner::Struct { members, span } = &ty.inner
        {
            let list = members
                .iter()
                .map(|mb| (mb.name.clone().unwrap_or_default(), mb.offset, layouter[mb.ty].size))
                .collect();
            return (*span, list);
        }
    }
    panic!("no struct {name}");
}

/// A value of each member type, every scalar in it distinct from every other scalar
/// of the struct (a counter), so that a member's bytes are found only at its own offset.
trait Distinct {
    fn distinct(next: &mut u32) -> Self;
}

impl Distinct for u32 {
    fn distinct(next: &mut u32) -> Self {
        *next += 1;
        *next
    }
}

impl Distinct for f32 {
    fn distinct(next: &mut u32) -> Self {
        u32::distinct(next) as f32
    }
}

impl<T: Distinct, const N: usize> Distinct for [T; N] {
    fn distinct(next: &mut u32) -> Self {
        std::array::from_fn(|_| T::distinct(next))
    }
}

impl<T: Distinct> Distinct for Vec4<T> {
    fn distinct(next: &mut u32) -> Self {
        Vec4(Distinct::distinct(next))
    }
}

impl Distinct for Mat4x4 {
    fn distinct(next: &mut u32) -> Self {
        Mat4x4(Distinct::distinct(next))
    }
}

/// A Rust struct as the program writes it (`$write`: uniform_bytes or storage_bytes),
/// each member set to distinct values, and each member's own bytes by name. The
/// struct expression names every field, so a Rust member left out of the list does not
/// compile.
macro_rules! rust_layout {
    ($write:ident, $t:ident { $($f:ident),* $(,)? }) => {{
        let mut next = 0;
        let value = $t { $($f: Distinct::distinct(&mut next)),* };
        let members: Vec<(String, Vec<u8>)> = vec![$((stringify!($f).to_string(), storage_bytes(&value.$f))),*];
        ($write(&value), members)
    }};
}

/// naga's members (name, offset, size) against the Rust struct's bytes: the same
/// names in the same order, the same size, and each Rust member's bytes at naga's
/// offset of the member of its name.
fn check(wgsl: (u32, Vec<(String, u32, u32)>), rust: (Vec<u8>, Vec<(String, Vec<u8>)>), name: &str) {
    let (span, members) = wgsl;
    let (bytes, fields) = rust;
    let names = |v: Vec<&String>| v.into_iter().cloned().collect::<Vec<_>>();
    assert_eq!(
        names(members.iter().map(|m| &m.0).collect()),
        names(fields.iter().map(|f| &f.0).collect()),
        "{name}: members (WGSL, Rust)"
    );
    assert_eq!(bytes.len() as u32, span, "{name}: size");
    for ((member, offset, size), (_, own)) in members.iter().zip(&fields) {
        assert_eq!(own.len() as u32, *size, "{name}.{member}: size");
        let (a, b) = (*offset as usize, (offset + size) as usize);
        assert_eq!(&bytes[a..b], own.as_slice(), "{name}.{member}: not at WGSL's offset {offset}");
    }
}

fn text_of(name: &str) -> String {
    match SHADERS.iter().find(|s| s.name == name) {
        Some(s) => s.text(),
        None => panic!("no shader {name}"),
    }
}

/// A viewer shader as src/view/render/mod.rs assembles it: common.wgsl, then the file.
fn view_text(body: &str) -> String {
    format!("{}\n{body}", include_str!("../shaders/view/common.wgsl"))
}

#[test]
fn rust_and_wgsl_struct_layouts_agree_member_by_member() {
    use sphview::gpu::collide::{Outcome, Segment};
    use sphview::gpu::params::{Level, Sensor, Sim, Step, Surf};
    use sphview::surface::Surfel;
    use sphview::view::render::Globals;
    use sphview::view::render::sensor::SensorUniform;
    let forces = module(&text_of("forces.wgsl"), "forces");
    check(
        struct_layout(&forces, "Sim"),
        rust_layout!(
            uniform_bytes,
            Sim {
                origin,
                dims,
                box_centre,
                box_inner,
                n,
                clamp_negative,
                h,
                support,
                support2,
                mass,
                poly6_c,
                spiky_c,
                visc_lap_c,
                bspline_c,
                rest_density,
                eos_k,
                eos_gamma,
                speed_of_sound,
                mu,
                alpha,
                beta,
                eta2,
                dt,
                v_max,
                wall_factor,
                central_eps,
            }
        ),
        "Sim",
    );
    check(
        struct_layout(&forces, "Step"),
        rust_layout!(uniform_bytes, Step { gravity, central, central_accel, friction_keep, central_on, friction_on }),
        "Step",
    );
    let scan = module(&text_of("prefix_sum.wgsl"), "prefix_sum");
    check(struct_layout(&scan, "Level"), rust_layout!(uniform_bytes, Level { n }), "Level");
    let spheres = module(&text_of("spheres.wgsl"), "spheres");
    check(
        struct_layout(&spheres, "Surf"),
        rust_layout!(uniform_bytes, Surf { window, grid, k, steps, field, refine, radius, zb_radius, res, halvings }),
        "Surf",
    );
    check(
        struct_layout(&spheres, "Surfel"),
        rust_layout!(storage_bytes, Surfel { pos, radius, normal, value }),
        "Surfel",
    );
    let sensor = module(&text_of("sensor.wgsl"), "sensor");
    check(
        struct_layout(&sensor, "Sensor"),
        rust_layout!(uniform_bytes, Sensor { origin, du, dv, k, quantity }),
        "Sensor",
    );
    let collide = module(&text_of("collide.wgsl"), "collide");
    check(struct_layout(&collide, "Segment"), rust_layout!(storage_bytes, Segment { centre, inner, a, v }), "Segment");
    check(
        struct_layout(&collide, "Outcome"),
        rust_layout!(storage_bytes, Outcome { point, normal, pos, vel }),
        "Outcome",
    );
    let common = module(&view_text(""), "view common");
    check(
        struct_layout(&common, "Globals"),
        rust_layout!(
            uniform_bytes,
            Globals { view_proj, view, proj, model, light, ramp, fluid, glass, outline, modes }
        ),
        "Globals",
    );
    let view_sensor = module(&view_text(include_str!("../shaders/view/sensor.wgsl")), "view sensor");
    check(
        struct_layout(&view_sensor, "Sensor"),
        rust_layout!(uniform_bytes, SensorUniform { lo, hi, mode, values }),
        "view Sensor",
    );
    let splats = module(&view_text(include_str!("../shaders/view/splats.wgsl")), "view splats");
    check(
        struct_layout(&splats, "Surfel"),
        rust_layout!(storage_bytes, Surfel { pos, radius, normal, value }),
        "view Surfel",
    );
}

#[test]
fn every_include_resolves_and_an_unknown_one_fails() {
    for src in SHADERS {
        assert!(src.try_text().is_ok(), "{}: {:?}", src.name, src.try_text().err());
        for inc in src.includes {
            assert!(sphview::gpu::INCLUDES.iter().any(|(n, _)| n == inc), "{}: {inc}", src.name);
        }
    }
    let bad = sphview::gpu::ShaderSource { name: "bad.wgsl", includes: &["kernel.wgsl"], body: "" };
    assert_eq!(bad.try_text(), Err("kernel.wgsl"));
    assert!(std::panic::catch_unwind(|| bad.text()).is_err());
}

/// The value of a WGSL `const NAME: u32` of a module.
fn u32_const(m: &naga::Module, name: &str) -> u32 {
    let (_, c) = m.constants.iter().find(|(_, c)| c.name.as_deref() == Some(name)).unwrap_or_else(|| panic!("{name}"));
    match m.global_expressions[c.init] {
        naga::Expression::Literal(naga::Literal::U32(v)) => v,
        ref e => panic!("{name} = {e:?}"),
    }
}

#[test]
fn the_wall_table_sizes_match_the_rust_tables() {
    use sphview::sim::wall::{CORNER_N, EDGE_N, WALL_N};
    let m = module(&text_of("forces.wgsl"), "forces");
    assert_eq!(u32_const(&m, "WALL_N") as usize, WALL_N);
    assert_eq!(u32_const(&m, "EDGE_N") as usize, EDGE_N);
    assert_eq!(u32_const(&m, "CORNER_N") as usize, CORNER_N);
}
