//! The window (winit 0.30): the scene drawn by the shared [`Renderer`] straight from
//! the simulation's buffers, the egui panel on top, keys and mouse. Resizing,
//! minimising, a lost or outdated surface and a lost device end or skip frames, never
//! panic (docs/viewer.md).

mod platform;
mod redraw;
pub mod scale;

use super::ViewError;
use super::controller::Controller;
use super::render::{Renderer, Show};
use super::surface::SurfaceView;
use super::ui::UiState;
use crate::gpu::Context;
use std::io::Write as _;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use web_time::Instant;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop, EventLoopProxy};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

/// Builds the controller once the window's device exists; returns it and a note for
/// the HUD (the calibration's).
pub type MakeController = Box<dyn FnOnce(Arc<Context>) -> Result<(Controller, String), ViewError>>;

pub struct WindowOptions {
    pub title: String,
    /// Close after this many drawn frames.
    pub exit_after_frames: Option<u64>,
    /// Where the screenshot key writes.
    pub screenshot_dir: PathBuf,
    /// What the first frame shows (the panel and the keys v and l change it after).
    pub show: Show,
}

/// Frames drawn and simulation done between the first frame and the close.
#[derive(Clone, Debug, Default)]
pub struct Played {
    pub frames: u64,
    pub wall: f64,
    pub steps: u64,
    pub simulated: f64,
    pub particles: u32,
    /// Why the health check stopped the live simulation, if it did.
    pub stopped: Option<String>,
}

impl Played {
    pub fn fps(&self) -> f64 {
        self.frames as f64 / self.wall.max(1e-9)
    }
}

/// How the window ended.
pub enum WindowEnd {
    /// Closed by the user or after `--exit-after-frames`.
    Closed(Played),
    /// No window could be opened (no display, or its creation failed): why, and the
    /// controller maker back, for the headless fallback.
    NoWindow(String, MakeController),
}

struct Gfx {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    ctx: Arc<Context>,
    controller: Controller,
    renderer: Renderer,
    /// The scene's reduced internal resolution on a software adapter (`scale`).
    scaled: Option<scale::Scaled>,
    shot: Option<Renderer>,
    producer: SurfaceView,
    egui: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    ui: UiState,
    note: String,
    adapter: String,
    lost: Arc<AtomicBool>,
    drag: Drag,
    fps: Fps,
}

/// The surfels and the sensor slice to draw, when shown and produced.
#[derive(Default)]
struct Drag {
    left: bool,
    right: bool,
    last: Option<(f64, f64)>,
}

/// Frames per second over the last half second.
struct Fps {
    since: Instant,
    frames: u32,
    value: f64,
}

impl Fps {
    fn tick(&mut self) {
        self.frames += 1;
        let dt = self.since.elapsed().as_secs_f64();
        if dt >= 0.5 {
            self.value = f64::from(self.frames) / dt;
            self.frames = 0;
            self.since = Instant::now();
        }
    }
}

/// The window's surface and device, or why there are none. They are made
/// asynchronously (a browser cannot block on its adapter) and arrive as the event
/// loop's user event, natively too: one way to open.
pub struct Ready(Result<(wgpu::Surface<'static>, Arc<Context>), ViewError>);

struct App {
    opts: WindowOptions,
    make: Option<MakeController>,
    proxy: EventLoopProxy<Ready>,
    /// The window while its surface and device are being made.
    opening: Option<Arc<Window>>,
    gfx: Option<Gfx>,
    frames: u64,
    /// The first frame's time, steps and simulated time.
    first: Option<(Instant, u64, f64)>,
    summary: Played,
    failure: Option<ViewError>,
    no_window: Option<String>,
}

/// winit's OS errors begin with their place in winit's source ("os error at
/// /root/.cargo/registry/…/linux/mod.rs:788: Failed to open connection to X server"):
/// a build path, not the user's. The message after it.
#[cfg(not(target_arch = "wasm32"))]
fn unplaced(e: &impl std::fmt::Display) -> String {
    let s = e.to_string();
    let after = s.strip_prefix("os error at ").and_then(|r| r.find(".rs:").map(|i| &r[i + 4..]));
    match after.and_then(|r| r.split_once(": ")) {
        Some((line, message)) if line.bytes().all(|b| b.is_ascii_digit()) => message.to_string(),
        _ => s,
    }
}

/// Opens the window and runs until it closes.
#[cfg(not(target_arch = "wasm32"))]
pub fn run(opts: WindowOptions, make: MakeController) -> Result<WindowEnd, ViewError> {
    let no_display = ["DISPLAY", "WAYLAND_DISPLAY"].iter().all(|v| std::env::var_os(v).is_none());
    if no_display {
        return Ok(WindowEnd::NoWindow("no display (neither DISPLAY nor WAYLAND_DISPLAY is set)".into(), make));
    }
    let event_loop = match EventLoop::with_user_event().build() {
        Ok(el) => el,
        Err(e) => return Ok(WindowEnd::NoWindow(format!("cannot connect to the display: {}", unplaced(&e)), make)),
    };
    let mut app = App::new(opts, make, event_loop.create_proxy());
    event_loop.run_app(&mut app).map_err(|e| ViewError::Window(e.to_string()))?;
    if let Some(e) = app.failure {
        return Err(e);
    }
    match (app.no_window, app.make) {
        (Some(why), Some(make)) => Ok(WindowEnd::NoWindow(why, make)),
        _ => Ok(WindowEnd::Closed(app.summary)),
    }
}

/// Starts the window in the page (its canvas `#sphview`, else one appended) and returns
/// at once: the browser runs the event loop; how it ends is shown in the page.
#[cfg(target_arch = "wasm32")]
pub fn spawn(opts: WindowOptions, make: MakeController) -> Result<(), ViewError> {
    use winit::platform::web::EventLoopExtWebSys as _;
    let event_loop = EventLoop::with_user_event().build().map_err(|e| ViewError::Window(e.to_string()))?;
    let app = App::new(opts, make, event_loop.create_proxy());
    event_loop.spawn_app(app);
    Ok(())
}

impl App {
    fn new(opts: WindowOptions, make: MakeController, proxy: EventLoopProxy<Ready>) -> Self {
        App {
            opts,
            make: Some(make),
            proxy,
            opening: None,
            gfx: None,
            frames: 0,
            first: None,
            summary: Played::default(),
            failure: None,
            no_window: None,
        }
    }

    /// Creates the window and starts making its surface and device ([`Ready`]).
    fn open(&mut self, el: &ActiveEventLoop) {
        let attrs = platform::attributes(
            Window::default_attributes()
                .with_title(self.opts.title.clone())
                .with_inner_size(winit::dpi::LogicalSize::new(1280.0, 720.0)),
        );
        match el.create_window(attrs) {
            Ok(w) => {
                let window = Arc::new(w);
                self.opening = Some(window.clone());
                let proxy = self.proxy.clone();
                platform::spawn(async move {
                    // The loop is gone when this fails: nothing is left to tell.
                    let _ = proxy.send_event(Ready(surface_context(window).await));
                });
            }
            Err(e) => self.no_window = Some(format!("cannot create a window: {e}")),
        }
    }

    /// Ends the loop when opening or a frame failed, telling the page why in a browser.
    fn end_on_failure(&mut self, el: &ActiveEventLoop) {
        let why = self.failure.as_ref().map(|e| e.to_string()).or_else(|| self.no_window.clone());
        if let Some(why) = why {
            platform::tell_failure(&why);
            el.exit();
        }
    }

    /// The window's surface and device have arrived: the controller, the renderer and
    /// the panel are made, and frames begin.
    fn ready(&mut self, ready: Ready) -> Result<(), ViewError> {
        let window = self.opening.take().ok_or_else(|| ViewError::Window("no window is opening".into()))?;
        let (surface, ctx) = match ready.0 {
            Ok(sc) => sc,
            Err(e) => {
                self.no_window = Some(format!("cannot draw to the window: {e}"));
                return Ok(());
            }
        };
        let make = self.make.take().ok_or_else(|| ViewError::Window("opened twice".into()))?;
        let (controller, note) = make(ctx.clone())?;
        let size = window.inner_size();
        let caps = surface.get_capabilities(&ctx.adapter);
        // The scene and the panel are drawn into an sRGB view; a canvas offers only
        // linear formats (rgba8unorm), which take an sRGB view instead.
        let format = caps.formats.iter().copied().find(|f| f.is_srgb()).unwrap_or(caps.formats[0]);
        let view_format = format.add_srgb_suffix();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps.alpha_modes[0],
            view_formats: if view_format == format { vec![] } else { vec![view_format] },
            color_space: wgpu::SurfaceColorSpace::Auto,
        };
        surface.configure(&ctx.device, &config);
        let lost = Arc::new(AtomicBool::new(false));
        let flag = lost.clone();
        ctx.device.set_device_lost_callback(move |_, why| {
            eprintln!("the GPU device was lost: {why}");
            flag.store(true, Ordering::SeqCst);
        });
        // Validation errors are reported, not turned into panics (wgpu's default).
        ctx.device.on_uncaptured_error(Arc::new(|e| eprintln!("GPU error: {e}")));
        let renderer = Renderer::new(&ctx.device, view_format, controller.params());
        let scaled = scale::reduces(&ctx.info).then(|| scale::Scaled::new(&ctx.device, view_format));
        let egui_ctx = egui::Context::default();
        if scaled.is_some() {
            scale::plain_panel(&egui_ctx);
        }
        let max_side = ctx.device.limits().max_texture_dimension_2d as usize;
        let egui = egui_winit::State::new(
            egui_ctx,
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(max_side),
        );
        let egui_renderer = egui_wgpu::Renderer::new(&ctx.device, view_format, egui_wgpu::RendererOptions::default());
        let mut ui = UiState::new(controller.params());
        ui.options.show = self.opts.show;
        let adapter = match scaled {
            Some(_) => format!("{}, the scene at half resolution", ctx.describe()),
            None => ctx.describe(),
        };
        // Best effort: a closed stdout does not stop the window.
        let _ = writeln!(std::io::stdout(), "window: {} on {adapter}", self.opts.title);
        self.gfx = Some(Gfx {
            window,
            surface,
            config,
            ctx,
            producer: SurfaceView::new(controller.params()),
            controller,
            renderer,
            scaled,
            shot: None,
            egui,
            egui_renderer,
            ui,
            note,
            adapter,
            lost,
            drag: Drag::default(),
            fps: Fps { since: Instant::now(), frames: 0, value: 0.0 },
        });
        Ok(())
    }
}

/// A surface for the window and a device that presents to it: the primary backends
/// first, then GL.
async fn surface_context(window: Arc<Window>) -> Result<(wgpu::Surface<'static>, Arc<Context>), ViewError> {
    let mut last = None;
    for backends in crate::gpu::context::BACKEND_ORDER {
        let instance = Context::window_instance(Box::new(window.clone()), backends);
        let surface = match instance.create_surface(window.clone()) {
            Ok(s) => s,
            Err(e) => {
                last = Some(ViewError::Window(format!("cannot create a surface: {e}")));
                continue;
            }
        };
        match Context::for_surface(&instance, &surface).await {
            Ok(ctx) => return Ok((surface, Arc::new(ctx))),
            Err(e) => last = Some(e.into()),
        }
    }
    Err(last.unwrap_or_else(|| ViewError::Window("no backend".into())))
}

impl ApplicationHandler<Ready> for App {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.gfx.is_some() || self.opening.is_some() || self.make.is_none() {
            return;
        }
        self.open(el);
        self.end_on_failure(el);
    }

    fn user_event(&mut self, el: &ActiveEventLoop, ready: Ready) {
        if let Err(e) = self.ready(ready) {
            self.failure = Some(e);
        }
        self.end_on_failure(el);
    }

    fn about_to_wait(&mut self, _el: &ActiveEventLoop) {
        if let Some(g) = &self.gfx {
            g.window.request_redraw();
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(g) = self.gfx.as_mut() else {
            return;
        };
        // egui takes every Tab for its focus; the viewer's Tab (the panel) wins unless a
        // text field has the keyboard.
        let tab = matches!(&event, WindowEvent::KeyboardInput { event: k, .. }
            if k.logical_key == Key::Named(NamedKey::Tab));
        let response = if tab && !g.egui.egui_ctx().egui_wants_keyboard_input() {
            egui_winit::EventResponse { repaint: true, consumed: false }
        } else {
            g.egui.on_window_event(&g.window, &event)
        };
        match event {
            WindowEvent::CloseRequested | WindowEvent::Destroyed => el.exit(),
            // A minimised window reports 0 × 0: nothing to configure until it returns.
            WindowEvent::Resized(size) if size.width > 0 && size.height > 0 => {
                g.config.width = size.width;
                g.config.height = size.height;
                g.surface.configure(&g.ctx.device, &g.config);
            }
            WindowEvent::KeyboardInput { event, .. } if !response.consumed && event.state == ElementState::Pressed => {
                let mut events = Vec::new();
                let st = g.controller.status();
                g.ui.key(&event.logical_key, &st, g.controller.params(), &mut events);
                self.send(events);
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let down = state == ElementState::Pressed && !response.consumed;
                match button {
                    MouseButton::Left => g.drag.left = down,
                    MouseButton::Right | MouseButton::Middle => g.drag.right = down,
                    _ => {}
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                let (x, y) = (position.x, position.y);
                if let Some((lx, ly)) = g.drag.last {
                    let h = f64::from(g.config.height.max(1));
                    let (dx, dy) = (((x - lx) / h) as f32, ((y - ly) / h) as f32);
                    if g.drag.left {
                        g.ui.camera.orbit(-3.0 * dx, 3.0 * dy);
                    } else if g.drag.right {
                        g.ui.camera.pan(dx, dy);
                    }
                }
                g.drag.last = Some((x, y));
            }
            WindowEvent::MouseWheel { delta, .. } if !response.consumed => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => (p.y / 40.0) as f32,
                };
                g.ui.camera.zoom(0.9f32.powf(lines));
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.redraw() {
                    self.failure = Some(e);
                    self.end_on_failure(el);
                }
                if self.gfx.as_ref().is_some_and(|g| g.ui.quit)
                    || self.opts.exit_after_frames.is_some_and(|n| self.frames >= n)
                {
                    el.exit();
                }
            }
            _ => {}
        }
    }
}
