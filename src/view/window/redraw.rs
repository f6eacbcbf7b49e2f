//! A frame of the window: the controller's steps, the scene, the panel on top, the
//! frame's events sent back; the screenshot key.

use super::{App, Played, platform};
use crate::view::ViewError;
use crate::view::controller::{Controller, Event};
use crate::view::render::sensor::SensorSource;
use crate::view::render::splats::SurfelSource;
use crate::view::render::{Frame, Renderer};
use crate::view::snapshot;
use crate::view::surface::{SurfaceView, sensor_params};
use crate::view::ui::{Hud, UiState};
use std::io::Write as _;
use std::sync::atomic::Ordering;
use web_time::Instant;

/// The surfels, the droplets and the sensor slice.
type Sources<'a> = (Option<SurfelSource<'a>>, Option<SurfelSource<'a>>, Option<SensorSource<'a>>);

fn sources<'a>(producer: &'a SurfaceView, ui: &UiState) -> Sources<'a> {
    let sensor = ui.sensor.on.then(|| producer.sensor(ui.sensor.style)).flatten();
    (producer.surfels(), producer.droplets(), sensor)
}

/// What the renderer draws this frame.
fn frame_of<'a>(
    controller: &'a Controller,
    ui: &'a UiState,
    surfels: Option<&'a SurfelSource<'a>>,
    droplets: Option<&'a SurfelSource<'a>>,
    sensor: Option<&'a SensorSource<'a>>,
) -> Frame<'a> {
    Frame {
        particles: controller.particles(),
        camera: &ui.camera,
        angle_deg: controller.angle_deg(),
        options: &ui.options,
        surfels,
        droplets,
        sensor,
    }
}

impl App {
    pub(super) fn send(&mut self, events: Vec<Event>) {
        let Some(g) = self.gfx.as_mut() else {
            return;
        };
        for e in events {
            if let Err(err) = g.controller.handle(e) {
                self.failure = Some(err);
            }
        }
    }

    pub(super) fn redraw(&mut self) -> Result<(), ViewError> {
        let Some(g) = self.gfx.as_mut() else {
            return Ok(());
        };
        if g.lost.load(Ordering::SeqCst) {
            return Err(ViewError::Window("the GPU device was lost; closing the window".into()));
        }
        if g.config.width == 0 || g.config.height == 0 || g.window.is_minimized() == Some(true) {
            return Ok(());
        }
        let frame = match g.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) => f,
            wgpu::CurrentSurfaceTexture::Suboptimal(f) => {
                // Drawn this time, reconfigured for the next.
                g.surface.configure(&g.ctx.device, &g.config);
                f
            }
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                g.surface.configure(&g.ctx.device, &g.config);
                return Ok(());
            }
            _ => return Ok(()),
        };
        g.controller.advance()?;
        let sensor_params = g.ui.sensor.on.then(|| sensor_params(&g.ui.sensor.style, g.ui.sensor.quantity));
        let wanted = g.ui.options.show.surfels() || sensor_params.is_some();
        g.producer.update(
            g.controller.extraction(wanted)?,
            g.ui.options.show.surfels(),
            g.ui.options.surface,
            sensor_params,
        )?;
        g.producer.fit_sensor(&g.ctx, &mut g.ui.sensor)?;
        let status = g.controller.status();
        let format = Some(g.config.format.add_srgb_suffix());
        let view = frame.texture.create_view(&wgpu::TextureViewDescriptor { format, ..Default::default() });
        let size = [g.config.width, g.config.height];
        let (device, queue) = (&g.ctx.device, &g.ctx.queue);
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        let (surfels, droplets, sensor) = sources(&g.producer, &g.ui);
        let scene = frame_of(&g.controller, &g.ui, surfels.as_ref(), droplets.as_ref(), sensor.as_ref());
        match &mut g.scaled {
            Some(scaled) => {
                let inner = super::scale::internal_size(size, true);
                let target = scaled.target(device, inner).clone();
                g.renderer.draw(device, queue, &mut enc, &target, inner, &scene);
                scaled.blit(device, &mut enc, &view);
            }
            None => g.renderer.draw(device, queue, &mut enc, &view, size, &scene),
        }

        let mut events = Vec::new();
        let input = g.egui.take_egui_input(&g.window);
        let hud = Hud { fps: g.fps.value, adapter: &g.adapter, note: &g.note };
        let params = g.controller.params().clone();
        let ctx = g.egui.egui_ctx().clone();
        let mut out = ctx.run_pass(input, |c| g.ui.panel(c, &status, &hud, &params, &mut events));
        g.egui.handle_platform_output(&g.window, out.platform_output);
        let jobs = ctx.tessellate(out.shapes, out.pixels_per_point);
        for (id, deltas) in &out.textures_delta.set {
            for delta in deltas {
                g.egui_renderer.update_texture(device, queue, *id, delta);
            }
        }
        let sd = egui_wgpu::ScreenDescriptor { size_in_pixels: size, pixels_per_point: out.pixels_per_point };
        let extra = g.egui_renderer.update_buffers(device, queue, &mut enc, &jobs, &sd);
        {
            let pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("panel"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            g.egui_renderer.render(&mut pass.forget_lifetime(), &jobs, &sd);
        }
        queue.submit(extra.into_iter().chain([enc.finish()]));
        g.window.pre_present_notify();
        queue.present(frame);
        for id in &out.textures_delta.free {
            g.egui_renderer.free_texture(id);
        }
        // Applied above; epaint asserts that no delta is dropped unapplied.
        out.textures_delta.clear();
        // Keeps the queue's finished work reclaimed without blocking.
        let _ = device.poll(wgpu::PollType::Poll);
        g.fps.tick();
        self.frames += 1;
        let first = *self.first.get_or_insert((Instant::now(), status.steps, status.time));
        self.summary = Played {
            frames: self.frames - 1,
            wall: first.0.elapsed().as_secs_f64(),
            steps: status.steps - first.1,
            simulated: status.time - first.2,
            particles: status.particles,
            stopped: status.stopped.clone(),
        };
        if g.ui.screenshot {
            g.ui.screenshot = false;
            // A browser takes its own screenshots; this one reads the GPU back, blocking.
            if crate::gpu::context::CAN_BLOCK {
                self.screenshot()?;
            }
        }
        platform::frame_drawn(&self.summary);
        self.send(events);
        Ok(())
    }

    /// Writes the scene (without the panel) at the window's size.
    fn screenshot(&mut self) -> Result<(), ViewError> {
        let Some(g) = self.gfx.as_mut() else {
            return Ok(());
        };
        let params = g.controller.params().clone();
        let shot = g.shot.get_or_insert_with(|| Renderer::new(&g.ctx.device, snapshot::FORMAT, &params));
        let (surfels, droplets, sensor) = sources(&g.producer, &g.ui);
        let picture = frame_of(&g.controller, &g.ui, surfels.as_ref(), droplets.as_ref(), sensor.as_ref());
        let img = snapshot::capture(&g.ctx, shot, &picture, [g.config.width, g.config.height])?;
        let stamp = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_millis());
        let path = self.opts.screenshot_dir.join(format!("sphview-{stamp}.png"));
        snapshot::save(&img, &path)?;
        let _ = writeln!(std::io::stdout(), "screenshot: {}", path.display());
        Ok(())
    }
}
