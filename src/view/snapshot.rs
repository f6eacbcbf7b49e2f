//! Offscreen pictures: a frame rendered into a texture, read back and written as PNG
//! (`sphview snapshot`, the screenshot key, the headless fallback).

use super::ViewError;
use super::render::{Frame, Renderer};
use super::surface::{SurfaceView, sensor_params};
use super::ui::UiState;
use crate::drive::{Source, Watch, advance_to, start_gpu};
use crate::gpu::particles::{ParticleBinding, ParticleLayout, UploadedState};
use crate::gpu::{Context, GpuSolver};
use crate::sim::solver::Solver;
use std::path::Path;
use std::sync::Arc;

/// The format offscreen pictures are rendered in.
pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Renders `frame` at `size` with `renderer` (built for [`FORMAT`]) and reads it back.
pub fn capture(
    ctx: &Context,
    renderer: &mut Renderer,
    frame: &Frame,
    size: [u32; 2],
) -> Result<image::RgbaImage, ViewError> {
    let [w, h] = [size[0].max(1), size[1].max(1)];
    let d = &ctx.device;
    let tex = d.create_texture(&wgpu::TextureDescriptor {
        label: Some("snapshot"),
        size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = tex.create_view(&wgpu::TextureViewDescriptor::default());
    // Rows of a texture copy are padded to 256 bytes.
    let row = (4 * w).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buf = d.create_buffer(&wgpu::BufferDescriptor {
        label: Some("snapshot pixels"),
        size: u64::from(row) * u64::from(h),
        usage: wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("snapshot") });
    renderer.draw(d, &ctx.queue, &mut enc, &view, [w, h], frame);
    enc.copy_texture_to_buffer(
        tex.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buf,
            layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(row), rows_per_image: Some(h) },
        },
        wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
    );
    ctx.queue.submit([enc.finish()]);
    let raw = ctx.read(&buf, 0, buf.size())?;
    let mut pixels = Vec::with_capacity((4 * w * h) as usize);
    for y in 0..h as usize {
        let start = y * row as usize;
        pixels.extend_from_slice(&raw[start..start + 4 * w as usize]);
    }
    image::RgbaImage::from_raw(w, h, pixels).ok_or_else(|| ViewError::Sim("snapshot size mismatch".into()))
}

/// Writes a picture as PNG (by the rule of [`crate::io::output`]).
pub fn save(img: &image::RgbaImage, path: &Path) -> Result<(), ViewError> {
    Ok(crate::io::output::write_png(path, img.as_raw(), [img.width(), img.height()], image::ExtendedColorType::Rgba8)?)
}

/// Parses "WxH".
pub fn parse_size(s: &str) -> Result<[u32; 2], ViewError> {
    let bad = || ViewError::Input(format!("--size must be WxH with 1 ≤ W, H ≤ 8192, got {s:?}"));
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.trim().parse().map_err(|_| bad())?, h.trim().parse().map_err(|_| bad())?);
    if !(1..=8192).contains(&w) || !(1..=8192).contains(&h) {
        return Err(bad());
    }
    Ok([w, h])
}

/// The picture of `source` at time `at` (the state at `at` by the rule of
/// [`crate::drive::source`]: a stored run's, or the scene simulated on the GPU with its
/// health checked, progress and interruption through `watch`), drawn with the view's
/// defaults changed by `adjust`; and the time of the state drawn.
pub fn of_source(
    ctx: &Arc<Context>,
    source: &Source,
    at: f64,
    size: [u32; 2],
    watch: &mut dyn Watch,
    adjust: impl FnOnce(&mut UiState),
) -> Result<(image::RgbaImage, f64), ViewError> {
    let params = source.params();
    let mut ui = UiState::new(&params);
    adjust(&mut ui);
    let mut renderer = Renderer::new(&ctx.device, FORMAT, &params);
    let mut producer = SurfaceView::new(&params);
    let sensor = ui.sensor.on.then(|| sensor_params(&ui.sensor.style, ui.sensor.quantity));
    let mut draw = |renderer: &mut Renderer,
                    particles: &ParticleBinding,
                    time: f64,
                    live: Option<&GpuSolver>|
     -> Result<(image::RgbaImage, f64), ViewError> {
        producer.update(live.map(|s| (s, 0)), ui.options.show.surfels(), ui.options.surface, sensor)?;
        // The slice's range fitted to it, as the window's first frame of it (src/view/sensor.rs).
        producer.fit_sensor(ctx, &mut ui.sensor)?;
        let (surfels, droplets) = (producer.surfels(), producer.droplets());
        let slice = ui.sensor.on.then(|| producer.sensor(ui.sensor.style)).flatten();
        let frame = Frame {
            particles,
            camera: &ui.camera,
            angle_deg: params.timeline.at(time).angle_deg,
            options: &ui.options,
            surfels: surfels.as_ref(),
            droplets: droplets.as_ref(),
            sensor: slice.as_ref(),
        };
        Ok((capture(ctx, renderer, &frame, size)?, time))
    };
    match source {
        Source::Stored { .. } => {
            let (_, s) = source.stored_at(at, watch)?;
            let up = UploadedState::new(&ctx.device, &ParticleLayout::new(&ctx.device), &s);
            draw(&mut renderer, up.binding(), s.time, None)
        }
        Source::Scene { .. } => {
            let mut run = start_gpu(source.live_scene(at)?, ctx)?;
            advance_to(&mut run, at, watch)?;
            draw(&mut renderer, run.solver.particles(), run.solver.time(), Some(&run.solver))
        }
    }
}
