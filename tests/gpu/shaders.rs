//! Every WGSL file parses and validates with naga (no GPU needed), in 2D and 3D and
//! for every specialisation (neighbour lists on and off), and the Rust uniform structs
//! match naga's layouts.

use sphview::gpu::{SHADERS, Specialisation};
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
        for bspline in [false, true] {
            for viscosity in 0..3 {
                for tait in [false, true] {
                    for central in [false, true] {
                        for friction in [false, true] {
                            for (symmetric, wall) in [(false, false), (false, true), (true, false), (true, true)] {
                                for neighbours in [0, 56] {
                                    out.push(Specialisation {
                                        dim,
                                        bspline,
                                        viscosity,
                                        tait,
                                        central,
                                        friction,
                                        symmetric,
                                        wall,
                                        neighbours,
                                    });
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

/// The Rust struct's members (name, offset, size), from the field names given: the
/// sizes must tile the struct, so a field left out of the list fails the check.
macro_rules! rust_layout {
    ($t:ty, [$($f:ident),* $(,)?]) => {{
        let z = <$t as bytemuck::Zeroable>::zeroed();
        let list: Vec<(String, u32, u32)> = vec![$((
            stringify!($f).to_string(),
            std::mem::offset_of!($t, $f) as u32,
            std::mem::size_of_val(&z.$f) as u32,
        )),*];
        (std::mem::size_of::<$t>() as u32, list)
    }};
}

fn check(wgsl: (u32, Vec<(String, u32, u32)>), rust: (u32, Vec<(String, u32, u32)>), name: &str) {
    assert_eq!(wgsl.0, rust.0, "{name}: size");
    let mut end = 0;
    for (w, r) in wgsl.1.iter().zip(&rust.1) {
        assert_eq!(w, r, "{name}: member (name, offset, size)");
        assert!(r.1 >= end, "{name}.{}: overlaps the previous member", r.0);
        end = r.1 + r.2;
    }
    assert_eq!(wgsl.1.len(), rust.1.len(), "{name}: member count (WGSL {:?}, Rust {:?})", wgsl.1, rust.1);
    assert_eq!(end, rust.0, "{name}: the listed Rust members do not fill the struct");
}

fn text_of(name: &str) -> String {
    match SHADERS.iter().find(|s| s.name == name) {
        Some(s) => s.text(),
        None => panic!("no shader {name}"),
    }
}

#[test]
fn rust_and_wgsl_struct_layouts_agree_member_by_member() {
    use sphview::gpu::params::{Level, Sensor, Sim, Step, Surf};
    use sphview::surface::Surfel;
    let forces = module(&text_of("forces.wgsl"), "forces");
    check(
        struct_layout(&forces, "Sim"),
        rust_layout!(
            Sim,
            [
                origin,
                dims,
                box_centre,
                box_inner,
                n,
                clamp_negative,
                pad0,
                pad1,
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
            ]
        ),
        "Sim",
    );
    check(
        struct_layout(&forces, "Step"),
        rust_layout!(Step, [gravity, central, central_accel, friction_keep, central_on, friction_on]),
        "Step",
    );
    let scan = module(&text_of("prefix_sum.wgsl"), "prefix_sum");
    check(struct_layout(&scan, "Level"), rust_layout!(Level, [n, pad0, pad1, pad2]), "Level");
    let spheres = module(&text_of("spheres.wgsl"), "spheres");
    check(
        struct_layout(&spheres, "Surf"),
        rust_layout!(Surf, [window, grid, k, steps, field, refine, radius, zb_radius, res, halvings]),
        "Surf",
    );
    check(struct_layout(&spheres, "Surfel"), rust_layout!(Surfel, [pos, radius, normal, value]), "Surfel");
    let sensor = module(&text_of("sensor.wgsl"), "sensor");
    check(struct_layout(&sensor, "Sensor"), rust_layout!(Sensor, [origin, du, dv, k, quantity, pad0, pad1]), "Sensor");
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
