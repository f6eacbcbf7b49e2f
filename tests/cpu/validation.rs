//! The product's model against theory and experiment (docs/model.md, validation): a
//! settled column with the default scene's choices (2D and 3D) against hydrostatics,
//! and the shipped 2D validation dam break against Martin & Moyce (1952), with the
//! closed box's energy never above its start.

use sphview::scene::{Block, Container, Scene, Timeline};
use sphview::study::validate::{self, DAM_BREAK_SCENE};

/// The default scene's model and resolution (kernel, h, spacing, EOS, viscosity, walls,
/// dt, v_max) on a column `height` m of water filling a box of side 0.4 m with a
/// narrow rounding, gravity 9.81 on. (With the nearest wall alone counted in the
/// density, the edges under-read and this column sank by 2.7 % in 3D, 1.4 % in 2D.)
fn column(dim: u32, height: f64) -> Scene {
    let mut s = Scene::builtin_default();
    s.dimension = dim;
    let d = dim as usize;
    let side = 0.4;
    let top = [side, height + 0.1, side];
    s.container = Container { min: vec![0.0; d], max: top[..d].to_vec(), corner_radius: 0.01 };
    let block_max = [side, height, side];
    s.fluid.block = vec![Block { min: vec![0.0; d], max: block_max[..d].to_vec(), velocity: None }];
    s.fluid.ball.clear();
    s.timeline = Timeline::default();
    s
}

#[test]
fn a_settled_column_is_hydrostatic() {
    // WCSPH pressures carry acoustic noise: averaged over 0.4 s (15 periods 4H/c0)
    // after 0.4 s of settling.
    let reports: Vec<_> =
        [2, 3].map(|dim| (dim, validate::tank(&column(dim, 0.2), 0.4, 0.4).expect("the column settles"))).into();
    for (dim, r) in &reports {
        println!("{dim}D column: {r:?}");
    }
    for (dim, r) in reports {
        let dh = r.settled_height / r.initial_height - 1.0;
        // The bottom layer's pressure against the floor's ρ0 g H.
        let dp = r.floor_pressure / r.floor_pressure_expected - 1.0;
        // Measured: −0.04 % (2D), −0.16 % (3D).
        assert!(dh.abs() < 0.01, "{dim}D: height {:.4} → {:.4}", r.initial_height, r.settled_height);
        assert!(
            dp.abs() < 0.05,
            "{dim}D: floor pressure {:.1} against {:.1}",
            r.floor_pressure,
            r.floor_pressure_expected
        );
        assert!(r.mean_compression <= 0.01, "{dim}D: mean compression {}", r.mean_compression);
    }
}

#[test]
fn the_dam_break_front_follows_martin_and_moyce_without_gaining_energy() {
    let s = Scene::parse(DAM_BREAK_SCENE, "validation dam break").expect("the shipped scene");
    let r = validate::dam_break(&s, validate::T_COMPARED, 20).expect("the dam break runs");
    println!(
        "{} particles: RMS Martin & Moyce {:.3} a, Koshizuka & Oka {:.3} a, energy gain {:.2e}",
        r.particles, r.rms_martin_moyce, r.rms_koshizuka_oka, r.max_energy_gain
    );
    assert!(r.particles >= 1500);
    assert!(r.rms_martin_moyce <= 0.25, "front RMS {:.3} a against Martin & Moyce", r.rms_martin_moyce);
    assert!(r.rms_koshizuka_oka <= 0.3, "front RMS {:.3} a against Koshizuka & Oka", r.rms_koshizuka_oka);
    assert!(r.max_energy_gain <= 0.01, "KE + PE rose {:.2e} above its start", r.max_energy_gain);
    let last = r.samples.last().expect("samples");
    assert!(last.t >= validate::T_COMPARED - 1e-9 && last.z > 3.0, "the front did not run: {last:?}");
}
