//! Every WGSL file parses and validates with naga (no GPU needed), in 2D and 3D and
//! for every specialisation, and the Rust uniform structs match naga's layouts.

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
                                out.push(Specialisation {
                                    dim,
                                    bspline,
                                    viscosity,
                                    tait,
                                    central,
                                    friction,
                                    symmetric,
                                    wall,
                                });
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

fn struct_layout(m: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
    for (_, ty) in m.types.iter() {
        if ty.name.as_deref() == Some(name)
            && let naga::TypeInner::Struct { members, span } = &ty.inner
        {
            return (*span, members.iter().map(|mb| (mb.name.clone().unwrap_or_default(), mb.offset)).collect());
        }
    }
    panic!("no struct {name}");
}

#[test]
fn rust_and_wgsl_struct_layouts_agree() {
    use sphview::gpu::params::{Level, Sim, Step};
    use std::mem::{offset_of, size_of};
    let m = module(&SHADERS[4].text(), "forces");
    let (size, members) = struct_layout(&m, "Sim");
    assert_eq!(size as usize, size_of::<Sim>());
    let offset = |name: &str| members.iter().find(|(n, _)| n == name).map(|(_, o)| *o as usize);
    assert_eq!(offset("dims"), Some(offset_of!(Sim, dims)));
    assert_eq!(offset("box_inner"), Some(offset_of!(Sim, box_inner)));
    assert_eq!(offset("n"), Some(offset_of!(Sim, n)));
    assert_eq!(offset("h"), Some(offset_of!(Sim, h)));
    assert_eq!(offset("bspline_c"), Some(offset_of!(Sim, bspline_c)));
    assert_eq!(offset("speed_of_sound"), Some(offset_of!(Sim, speed_of_sound)));
    assert_eq!(offset("eta2"), Some(offset_of!(Sim, eta2)));
    assert_eq!(offset("central_eps"), Some(offset_of!(Sim, central_eps)));
    let (size, members) = struct_layout(&m, "Step");
    assert_eq!(size as usize, size_of::<Step>());
    let offset = |name: &str| members.iter().find(|(n, _)| n == name).map(|(_, o)| *o as usize);
    assert_eq!(offset("central"), Some(offset_of!(Step, central)));
    assert_eq!(offset("central_accel"), Some(offset_of!(Step, central_accel)));
    assert_eq!(offset("friction_on"), Some(offset_of!(Step, friction_on)));
    let m = module(&SHADERS[1].text(), "prefix_sum");
    assert_eq!(struct_layout(&m, "Level").0 as usize, size_of::<Level>());
}
