//! Offscreen pictures: a frame rendered into a texture, read back and written as PNG
//! (`sphview snapshot`, the screenshot key, the headless fallback).

#[cfg(feature = "desktop")]
mod of_source;

use super::ViewError;
use super::render::{Frame, Renderer};
use crate::gpu::Context;
use std::path::Path;

#[cfg(feature = "desktop")]
pub use of_source::of_source;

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
