//! The wgpu instance, adapter, device and queue, chosen from the environment
//! (`WGPU_BACKEND`, `WGPU_ADAPTER_NAME`, `WGPU_POWER_PREF`, as wgpu's helpers read
//! them), headless or compatible with a window's surface.

use thiserror::Error;

#[derive(Debug, Error)]
pub enum GpuError {
    #[error(
        "no GPU adapter found{0}: install a Vulkan driver (for a CPU software adapter: \
         `apt install mesa-vulkan-drivers`, Mesa's lavapipe), or use --backend cpu"
    )]
    NoAdapter(String),
    #[error(
        "the browser offers WebGPU but no adapter for it: turn on its hardware acceleration, or \
         start Chrome or Chromium with --enable-unsafe-webgpu (chrome://gpu says why it has none)"
    )]
    NoBrowserAdapter,
    #[error("WGPU_ADAPTER_NAME={name} names no adapter; the adapters are: {available} (unset it, or name one of them)")]
    NoAdapterNamed { name: String, available: String },
    #[error("cannot open the device of adapter {adapter}: {source}")]
    Device { adapter: String, source: wgpu::RequestDeviceError },
    #[error("the scene needs {needed} bytes for {what}, beyond the device limit {limit} = {max}")]
    Limit { what: String, needed: u64, limit: &'static str, max: u64 },
    #[error(
        "{what} binds {needed} storage buffers in one shader stage, and this device allows \
         {max} (max_storage_buffers_per_shader_stage)"
    )]
    Bindings { what: &'static str, needed: u32, max: u32 },
    #[error("GPU error: {0}")]
    Wgpu(String),
    #[error(transparent)]
    Surface(#[from] crate::surface::SurfaceError),
}

/// One headless device.
pub struct Context {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// Timestamp queries inside compute passes are available.
    pub timestamps: bool,
    /// Subgroup operations are enabled, so `density` runs its subgroup entry (docs/gpu.md,
    /// subgroups); off when the adapter lacks them (or has subgroups under 8 lanes) or
    /// `SPHVIEW_NO_SUBGROUPS` is set.
    pub subgroups: bool,
}

/// The instance for `backends`, unless `WGPU_BACKEND` names others. The default tries
/// the primary backends (Vulkan, Metal, DX12) before GL: GL's EGL probes a display
/// server, which headless prints errors about, and is the last resort anyway.
#[cfg(not(target_arch = "wasm32"))]
fn instance(backends: wgpu::Backends) -> wgpu::Instance {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    if std::env::var_os("WGPU_BACKEND").is_none() {
        desc.backends = backends;
    }
    wgpu::Instance::new(desc)
}

/// Whether this build may wait for the GPU: a browser's main thread may not (its
/// readbacks arrive a frame late, src/gpu/solver/late.rs), so what needs a blocking
/// readback (the sensor's range fit, the screenshot key) is left out there.
pub const CAN_BLOCK: bool = cfg!(not(target_arch = "wasm32"));

/// The primary backends, then GL.
pub const BACKEND_ORDER: [wgpu::Backends; 2] = [wgpu::Backends::PRIMARY, wgpu::Backends::GL];

fn env_note() -> String {
    let vars: Vec<String> = ["WGPU_BACKEND", "WGPU_ADAPTER_NAME"]
        .iter()
        .filter_map(|v| std::env::var(v).ok().map(|x| format!("{v}={x}")))
        .collect();
    if vars.is_empty() { String::new() } else { format!(" (with {})", vars.join(", ")) }
}

/// The adapter of `instance` the environment picks (one that presents to `surface`
/// when given): the first whose name contains `WGPU_ADAPTER_NAME` (case-insensitive),
/// else the default for `WGPU_POWER_PREF`. wgpu's own `initialize_adapter_from_env`
/// panics when the name matches nothing; this gives `None` instead.
async fn pick(instance: &wgpu::Instance, surface: Option<&wgpu::Surface<'_>>) -> Option<wgpu::Adapter> {
    match std::env::var("WGPU_ADAPTER_NAME") {
        Ok(name) => {
            let name = name.to_lowercase();
            instance.enumerate_adapters(wgpu::Backends::all()).await.into_iter().find(|a| {
                a.get_info().name.to_lowercase().contains(&name) && surface.is_none_or(|s| a.is_surface_supported(s))
            })
        }
        Err(_) => instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::from_env().unwrap_or_default(),
                compatible_surface: surface,
                ..Default::default()
            })
            .await
            .ok(),
    }
}

/// Waits for `f` on a native thread; the browser has no thread to block (its path
/// awaits instead, docs/web.md).
#[cfg(not(target_arch = "wasm32"))]
pub fn block_on<F: std::future::Future>(f: F) -> F::Output {
    pollster::block_on(f)
}

/// A GPU future waited for: natively blocked on; in a browser, where nothing may block,
/// an error that names the blocking call (its `_async` twin awaits instead).
pub fn blocking<T, E: From<GpuError>>(f: impl std::future::Future<Output = Result<T, E>>) -> Result<T, E> {
    #[cfg(not(target_arch = "wasm32"))]
    return block_on(f);
    #[cfg(target_arch = "wasm32")]
    {
        drop(f);
        Err(GpuError::Wgpu("a blocking GPU readback was asked for in a browser (its _async twin awaits)".into()).into())
    }
}

/// The error an error scope caught, if any: waited for natively; in the browser the
/// scope is popped in the background and what it caught goes to the console, since
/// nothing may block there (an uncaptured error still reaches the device's handler).
pub fn scope_error(scope: wgpu::ErrorScopeGuard) -> Option<GpuError> {
    #[cfg(not(target_arch = "wasm32"))]
    return block_on(scope.pop()).map(|e| GpuError::Wgpu(e.to_string()));
    #[cfg(target_arch = "wasm32")]
    {
        let popped = scope.pop();
        wasm_bindgen_futures::spawn_local(async move {
            if let Some(e) = popped.await {
                web_sys::console::error_1(&format!("GPU error: {e}").into());
            }
        });
        None
    }
}

/// The headless adapter the environment picks, trying [`BACKEND_ORDER`] in turn.
#[cfg(not(target_arch = "wasm32"))]
fn env_adapter() -> Result<wgpu::Adapter, GpuError> {
    BACKEND_ORDER.iter().find_map(|&b| block_on(pick(&instance(b), None))).ok_or_else(|| {
        match std::env::var("WGPU_ADAPTER_NAME") {
            Ok(name) => {
                let names: Vec<String> = adapters().into_iter().map(|a| a.name).collect();
                let available = if names.is_empty() { "none".to_string() } else { names.join(", ") };
                GpuError::NoAdapterNamed { name, available }
            }
            Err(_) => GpuError::NoAdapter(env_note()),
        }
    })
}

impl Context {
    /// The adapter the environment picks, with its own limits and timestamp queries
    /// when it has them.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn new() -> Result<Self, GpuError> {
        block_on(Self::open(env_adapter()?, None))
    }

    /// [`Context::new`] with at most `storage` storage buffers a shader stage, as a
    /// browser grants (10 in Chromium on SwiftShader): the web path's passes, checked
    /// natively (docs/web.md).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn with_storage_limit(storage: u32) -> Result<Self, GpuError> {
        block_on(Self::open(env_adapter()?, Some(storage)))
    }

    /// A browser opens its device only asynchronously ([`Context::browser`]).
    #[cfg(target_arch = "wasm32")]
    pub fn new() -> Result<Self, GpuError> {
        Err(GpuError::Wgpu("in a browser the device is opened asynchronously (Context::browser)".into()))
    }

    /// The browser's WebGPU adapter and a device of its own, without a canvas (the
    /// page's calibration measures on it, docs/web.md).
    #[cfg(target_arch = "wasm32")]
    pub async fn browser() -> Result<Self, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        desc.backends = wgpu::Backends::BROWSER_WEBGPU;
        let adapter = pick(&wgpu::Instance::new(desc), None).await.ok_or(GpuError::NoBrowserAdapter)?;
        Self::open(adapter, None).await
    }

    /// The instance for a window on `display` with `backends` (one of
    /// [`BACKEND_ORDER`], tried in turn), unless `WGPU_BACKEND` names others.
    pub fn window_instance(
        display: Box<dyn wgpu::wgt::WgpuHasDisplayHandle>,
        backends: wgpu::Backends,
    ) -> wgpu::Instance {
        let mut desc = wgpu::InstanceDescriptor::new_with_display_handle_from_env(display);
        if std::env::var_os("WGPU_BACKEND").is_none() {
            desc.backends = backends;
        }
        wgpu::Instance::new(desc)
    }

    /// An adapter of `instance` that can present to `surface`, picked and opened like
    /// [`Context::new`]'s.
    pub async fn for_surface(instance: &wgpu::Instance, surface: &wgpu::Surface<'_>) -> Result<Self, GpuError> {
        let adapter = pick(instance, Some(surface)).await.ok_or_else(no_window_adapter)?;
        Self::open(adapter, None).await
    }

    async fn open(adapter: wgpu::Adapter, storage: Option<u32>) -> Result<Self, GpuError> {
        let info = adapter.get_info();
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        // density_sg.wgsl broadcasts from lanes 0..7.
        let subgroups = adapter.features().contains(wgpu::Features::SUBGROUP)
            && info.subgroup_min_size >= 8
            && std::env::var_os("SPHVIEW_NO_SUBGROUPS").is_none();
        let mut required_features = wgpu::Features::empty();
        required_features.set(wgpu::Features::TIMESTAMP_QUERY, timestamps);
        required_features.set(wgpu::Features::SUBGROUP, subgroups);
        let mut required_limits = adapter.limits();
        if let Some(n) = storage {
            required_limits.max_storage_buffers_per_shader_stage =
                required_limits.max_storage_buffers_per_shader_stage.min(n);
        }
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("sphview device"),
                required_features,
                required_limits,
                ..Default::default()
            })
            .await
            .map_err(|source| GpuError::Device { adapter: info.name.clone(), source })?;
        Ok(Self { adapter, device, queue, info, timestamps, subgroups })
    }

    /// "name (backend, device type)"; browsers hide the name.
    pub fn describe(&self) -> String {
        let name = if self.info.name.is_empty() { "unnamed adapter" } else { &self.info.name };
        format!("{name} ({:?}, {:?})", self.info.backend, self.info.device_type)
    }

    /// Copies `size` bytes of `buf` from `offset` to the host, waiting for the queue
    /// (natively; a browser may only [`Context::read_async`]).
    pub fn read(&self, buf: &wgpu::Buffer, offset: u64, size: u64) -> Result<Vec<u8>, GpuError> {
        blocking(self.read_async(buf, offset, size))
    }

    /// Copies `size` bytes of `buf` from `offset` to the host once the queue has done
    /// the work submitted so far: awaited (the browser's way), or, natively, waited for.
    pub async fn read_async(&self, buf: &wgpu::Buffer, offset: u64, size: u64) -> Result<Vec<u8>, GpuError> {
        let d = &self.device;
        let staging = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
        enc.copy_buffer_to_buffer(buf, offset, &staging, 0, size);
        self.queue.submit([enc.finish()]);
        let (tx, rx) = futures_channel::oneshot::channel();
        staging.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        self.arrived(rx).await?.map_err(|e| GpuError::Wgpu(e.to_string()))?;
        let out = staging.get_mapped_range(..).map_err(|e| GpuError::Wgpu(format!("{e:?}")))?.to_vec();
        staging.unmap();
        Ok(out)
    }

    /// Resolves once the work submitted so far is done (awaited, or natively waited for).
    pub async fn settled(&self) -> Result<(), GpuError> {
        let (tx, rx) = futures_channel::oneshot::channel();
        self.queue.on_submitted_work_done(move || {
            let _ = tx.send(());
        });
        self.arrived(rx).await
    }

    /// What a GPU callback sends on `rx`: natively the device is polled until it has
    /// run; in a browser the callback comes by itself.
    async fn arrived<T>(&self, rx: futures_channel::oneshot::Receiver<T>) -> Result<T, GpuError> {
        if CAN_BLOCK {
            self.wait()?;
        }
        rx.await.map_err(|_| GpuError::Wgpu("the GPU dropped a callback it was given".into()))
    }

    /// Waits until the submitted work is done.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| GpuError::Wgpu(e.to_string()))?;
        Ok(())
    }

    /// Storage buffers one shader stage may bind on this device (10 in the browsers
    /// seen; passes that would bind more are split where they can, docs/web.md).
    pub fn storage_per_stage(&self) -> u32 {
        self.device.limits().max_storage_buffers_per_shader_stage
    }

    /// Fails, naming the limit, when a storage buffer of `bytes` does not fit.
    pub fn check_storage(&self, what: &str, bytes: u64) -> Result<(), GpuError> {
        let l = self.device.limits();
        let over =
            |limit: &'static str, max: u64| GpuError::Limit { what: what.to_string(), needed: bytes, limit, max };
        if bytes > l.max_storage_buffer_binding_size {
            return Err(over("max_storage_buffer_binding_size", l.max_storage_buffer_binding_size));
        }
        if bytes > l.max_buffer_size {
            return Err(over("max_buffer_size", l.max_buffer_size));
        }
        Ok(())
    }
}

/// No adapter can present to the window: the desktop's advice, or the browser's.
fn no_window_adapter() -> GpuError {
    if cfg!(target_arch = "wasm32") {
        GpuError::NoBrowserAdapter
    } else {
        GpuError::NoAdapter(format!(" for the window{}", env_note()))
    }
}

/// Every adapter the environment's backends offer (GL's only when no primary one).
#[cfg(not(target_arch = "wasm32"))]
pub fn adapters() -> Vec<wgpu::AdapterInfo> {
    for b in BACKEND_ORDER {
        let found: Vec<wgpu::AdapterInfo> =
            block_on(instance(b).enumerate_adapters(wgpu::Backends::all())).iter().map(|a| a.get_info()).collect();
        if !found.is_empty() {
            return found;
        }
    }
    Vec::new()
}
