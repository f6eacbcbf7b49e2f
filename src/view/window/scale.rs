//! On a software adapter (lavapipe, a browser's SwiftShader) the scene is drawn at a
//! reduced internal resolution, half the window's on each side but not below 640 × 360,
//! and scaled up to the window with linear filtering; the panel is drawn over it at
//! full size, without its shadows (docs/viewer.md, "Watchable on every machine").
//! `SPHVIEW_FULL_RESOLUTION` turns both off.

use crate::view::render::picture_texture;

/// The smallest internal resolution the scene is drawn at.
pub const FLOOR: [u32; 2] = [640, 360];

/// The size the scene is drawn at in a window of `size`: the window's own on a hardware
/// adapter, else half of it on each side, at least [`FLOOR`] (or the window, if smaller).
pub fn internal_size(size: [u32; 2], software: bool) -> [u32; 2] {
    if !software {
        return size;
    }
    let side = |s: u32, floor: u32| (s / 2).max(floor.min(s)).max(1);
    [side(size[0], FLOOR[0]), side(size[1], FLOOR[1])]
}

/// Whether the window draws at a reduced resolution on this adapter.
pub fn reduces(info: &wgpu::AdapterInfo) -> bool {
    info.device_type == wgpu::DeviceType::Cpu && std::env::var_os("SPHVIEW_FULL_RESOLUTION").is_none()
}

/// The panel without window and popup shadows: their soft edges, blended over the whole
/// of each window's margin, cost a software adapter about a fifth of a frame at 1 k
/// particles (docs/benchmarks.md).
pub fn plain_panel(ctx: &egui::Context) {
    ctx.all_styles_mut(|s| {
        s.visuals.window_shadow = egui::epaint::Shadow::NONE;
        s.visuals.popup_shadow = egui::epaint::Shadow::NONE;
    });
}

/// The internal colour target and the blit that scales it up.
pub struct Scaled {
    blitter: wgpu::util::TextureBlitter,
    format: wgpu::TextureFormat,
    target: Option<([u32; 2], wgpu::TextureView)>,
}

impl Scaled {
    /// For frames whose views are in `format`.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let blitter =
            wgpu::util::TextureBlitterBuilder::new(device, format).sample_type(wgpu::FilterMode::Linear).build();
        Self { blitter, format, target: None }
    }

    /// The internal target of `size`, made anew when the size changes.
    pub fn target(&mut self, device: &wgpu::Device, size: [u32; 2]) -> &wgpu::TextureView {
        if self.target.as_ref().is_none_or(|(s, _)| *s != size) {
            let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
            let view = picture_texture(device, "scene at the internal resolution", size, self.format, usage);
            self.target = Some((size, view));
        }
        &self.target.as_ref().expect("set above").1
    }

    /// Scales the internal target up onto `view` (the whole of it).
    pub fn blit(&self, device: &wgpu::Device, enc: &mut wgpu::CommandEncoder, view: &wgpu::TextureView) {
        if let Some((_, source)) = &self.target {
            self.blitter.copy(device, enc, source, view);
        }
    }
}
