//! Every WGSL module parses and validates with naga (no GPU needed): the compute
//! shaders in 2D and 3D and for every specialisation (neighbour lists on and off), and
//! the viewer's; their includes are assembled once each, each one a shader lists is
//! needed, and the Rust structs shared with them match naga's layouts.

use sphview::gpu::shader::ShaderSource;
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
                                for (neighbour_slots, dfsph) in [(0, false), (56, false), (0, true), (56, true)] {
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
                                        dfsph,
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

/// Every shader: the compute stages' and the viewer's.
fn all_shaders() -> impl Iterator<Item = ShaderSource> {
    SHADERS.into_iter().chain(sphview::view::render::SHADERS)
}

fn text_of(name: &str) -> String {
    match all_shaders().find(|s| s.name == name) {
        Some(s) => s.text(),
        None => panic!("no shader {name}"),
    }
}

#[test]
fn rust_and_wgsl_struct_layouts_agree_member_by_member() {
    use sphview::gpu::collide::{Collision, Segment};
    use sphview::gpu::params::{Control, HealthRecord, ScanLevel, Sensor, Sim, Step, Surf, TimelineHead};
    use sphview::surface::Surfel;
    use sphview::view::render::Globals;
    use sphview::view::render::impostors::ImpostorUniform;
    use sphview::view::render::sensor::SensorUniform;
    use sphview::view::render::water::WaterUniform;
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
                dfsph_error,
                dfsph_step,
                max_iterations,
                min_neighbours,
            }
        ),
        "Sim",
    );
    check(
        struct_layout(&forces, "Step"),
        rust_layout!(
            uniform_bytes,
            Step { gravity, central, central_accel, friction_keep, central_on, friction_on, slot, until_hi, until_lo }
        ),
        "Step",
    );
    let dfsph = module(&text_of("dfsph.wgsl"), "dfsph");
    check(
        struct_layout(&dfsph, "Control"),
        rust_layout!(
            storage_bytes,
            Control {
                full,
                dt,
                dt_last,
                time_hi,
                time_lo,
                land,
                iterations,
                done,
                div_iterations,
                div_error,
                dens_iterations,
                dens_error,
                capped,
            }
        ),
        "Control",
    );
    let timeline = module(&text_of("timeline.wgsl"), "timeline");
    check(
        struct_layout(&timeline, "TimelineHead"),
        rust_layout!(uniform_bytes, TimelineHead { gravity_n, angle_n, central_n, gravity_on, central_on, turn_deg }),
        "TimelineHead",
    );
    let health = module(&text_of("health.wgsl"), "health");
    check(
        struct_layout(&health, "HealthRecord"),
        rust_layout!(
            storage_bytes,
            HealthRecord {
                nf,
                nf_id,
                out,
                out_id,
                fast,
                v2,
                ke,
                cap,
                pe,
                u,
                time_hi,
                time_lo,
                dt,
                div_iterations,
                dens_iterations,
                dens_error,
                capped,
            }
        ),
        "HealthRecord",
    );
    let scan = module(&text_of("prefix_sum.wgsl"), "prefix_sum");
    check(struct_layout(&scan, "ScanLevel"), rust_layout!(uniform_bytes, ScanLevel { n }), "ScanLevel");
    let spheres = module(&text_of("spheres.wgsl"), "spheres");
    check(
        struct_layout(&spheres, "Surf"),
        rust_layout!(
            uniform_bytes,
            Surf {
                window,
                grid,
                k,
                steps,
                field,
                refine,
                radius,
                zb_radius,
                res,
                halvings,
                spray,
                droplet_radius,
                rim,
                cap,
                lean2,
                lo,
                hi
            }
        ),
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
        struct_layout(&collide, "Collision"),
        rust_layout!(storage_bytes, Collision { point, normal, pos, vel }),
        "Collision",
    );
    let impostors = module(&text_of("view/impostors.wgsl"), "view impostors");
    check(
        struct_layout(&impostors, "Globals"),
        rust_layout!(
            uniform_bytes,
            Globals { view_proj, view, proj, model, light, ramp, fluid, glass, outline, modes }
        ),
        "Globals",
    );
    let water = module(&text_of("view/water.wgsl"), "view water");
    check(
        struct_layout(&water, "Water"),
        rust_layout!(uniform_bytes, WaterUniform { inv_view, screen, blur, absorb, deep, splat }),
        "Water",
    );
    check(struct_layout(&impostors, "Impostor"), rust_layout!(uniform_bytes, ImpostorUniform { screen }), "Impostor");
    let view_sensor = module(&text_of("view/sensor.wgsl"), "view sensor");
    check(
        struct_layout(&view_sensor, "Sensor"),
        rust_layout!(uniform_bytes, SensorUniform { lo, hi, mode, values }),
        "view Sensor",
    );
}

#[test]
fn the_viewer_shaders_parse_and_validate() {
    for src in sphview::view::render::SHADERS {
        validate(&module(&src.text(), src.name), src.name);
    }
}

#[test]
fn each_include_comes_once_after_the_includes_it_needs() {
    for src in all_shaders() {
        let order = src.includes_in_order();
        for (k, inc) in order.iter().enumerate() {
            assert_eq!(order.iter().filter(|o| o.name == inc.name).count(), 1, "{}: {} twice", src.name, inc.name);
            for need in inc.needs {
                assert!(
                    order[..k].iter().any(|o| o.name == need.name),
                    "{}: {} before {}",
                    src.name,
                    inc.name,
                    need.name
                );
            }
        }
        assert!(src.includes.iter().all(|i| order.iter().any(|o| o.name == i.name)), "{}", src.name);
    }
}

/// Each include a shader lists is needed: without it (unless another include brings
/// it in) the module no longer parses or validates. So a missing include fails loudly,
/// naming the shader, and a shader lists no include it does not use.
#[test]
fn each_listed_include_is_needed() {
    for src in all_shaders() {
        for (k, inc) in src.includes.iter().enumerate() {
            let rest: Vec<_> = src.includes.iter().enumerate().filter(|&(j, _)| j != k).map(|(_, &i)| i).collect();
            let less = ShaderSource { includes: Vec::leak(rest), ..src };
            if less.includes_in_order().iter().any(|o| o.name == inc.name) {
                continue;
            }
            let text = less.text();
            let valid = naga::front::wgsl::parse_str(&text).ok().is_some_and(|m| {
                naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
                    .validate(&m)
                    .is_ok()
            });
            assert!(!valid, "{} validates without {}, which it lists", src.name, inc.name);
        }
    }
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

/// DFSPH's entry points each bind only the part of group 0 they use (a browser grants 10
/// storage buffers a stage, docs/web.md): what `dfsph::uses` lists is what naga finds.
#[test]
fn each_dfsph_entry_point_binds_what_it_uses_and_at_most_its_stated_storage() {
    use sphview::gpu::dfsph;
    let text = dfsph::SHADER.text();
    let m = module(&text, dfsph::SHADER.name);
    let info = validate(&m, dfsph::SHADER.name);
    let mut most = 0;
    for (k, ep) in m.entry_points.iter().enumerate() {
        let f = info.get_entry_point(k);
        let used_in = |group: u32| -> Vec<(u32, bool)> {
            let mut v: Vec<(u32, bool)> = m
                .global_variables
                .iter()
                .filter(|&(h, _)| !f[h].is_empty())
                .filter_map(|(_, g)| {
                    let b = g.binding.as_ref().filter(|b| b.group == group)?;
                    Some((b.binding, matches!(g.space, naga::AddressSpace::Storage { .. })))
                })
                .collect();
            v.sort_unstable();
            v
        };
        let (g0, g1) = (used_in(0), used_in(1));
        let bindings: Vec<u32> = g0.iter().map(|b| b.0).collect();
        assert_eq!(bindings, dfsph::uses(&ep.name), "{}: the bindings naga finds it uses", ep.name);
        let storage = g0.iter().chain(&g1).filter(|b| b.1).count();
        println!("{}: group 0 {bindings:?}, group 1 {g1:?}, {storage} storage buffers", ep.name);
        most = most.max(storage);
    }
    assert_eq!(most, dfsph::STORAGE as usize, "the most storage buffers an entry point binds");
}
