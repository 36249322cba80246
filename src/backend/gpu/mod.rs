//! The GPU backend: WGSL compute shaders (`shaders/`) through wgpu. Every wgpu call of the
//! project lives in this module.
//!
//! One thread fills one output word and a word of "unsure" flags; unsure tuples are decided on
//! the CPU by the reference, so the maps are the reference's bits. A tile is split into
//! sub-tiles that respect the adapter's buffer limits; sub-tile i+1 is computing while sub-tile
//! i is read back and resolved (two sets of buffers), so memory on both sides stays at two
//! sub-tiles whatever the map size.

mod engine;
mod filler;
mod slot;
mod solid;

use super::{Backend, Filler};
use crate::model::ModelRef;
use crate::{Error, Result};
use engine::Engine;
use filler::GpuFiller;
use std::sync::Arc;

/// The planar shader source: the constants shared with Rust, the shared pieces, then the map
/// kernels.
pub fn shader_source() -> String {
    [
        &super::shared::wgsl_prelude(),
        include_str!("../../../shaders/shared/u64.wgsl"),
        include_str!("../../../shaders/shared/colex.wgsl"),
        include_str!("../../../shaders/shared/certify.wgsl"),
        include_str!("../../../shaders/maps.wgsl"),
    ]
    .concat()
}

/// The solid shader source, built the same way.
pub fn solid_shader_source() -> String {
    [
        &super::shared::wgsl_prelude(),
        include_str!("../../../shaders/shared/u64.wgsl"),
        include_str!("../../../shaders/shared/colex.wgsl"),
        include_str!("../../../shaders/solid.wgsl"),
    ]
    .concat()
}

/// Where a named or automatic choice of adapter looks.
fn instance() -> wgpu::Instance {
    wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env())
}

/// Every adapter wgpu can see, as (name, backend, device type).
pub fn adapters() -> Vec<wgpu::AdapterInfo> {
    pollster::block_on(instance().enumerate_adapters(wgpu::Backends::all())).iter().map(|a| a.get_info()).collect()
}

/// Whether this machine may have a hardware GPU at all. On Linux a GPU driver exposes a render
/// node or an NVIDIA device file; without one, `auto` goes straight to the CPU backend instead
/// of starting a Vulkan instance (which costs time and makes software drivers print noise).
pub(super) fn hardware_may_exist() -> bool {
    if cfg!(target_os = "linux") {
        let render = std::fs::read_dir("/dev/dri")
            .map(|d| d.flatten().any(|e| e.file_name().to_string_lossy().starts_with("renderD")))
            .unwrap_or(false);
        render || std::path::Path::new("/dev/nvidia0").exists()
    } else {
        true
    }
}

/// Whether an adapter is real hardware (a software rasteriser such as lavapipe reports `Cpu`).
fn is_hardware(info: &wgpu::AdapterInfo) -> bool {
    !matches!(info.device_type, wgpu::DeviceType::Cpu)
}

/// WGSL compute shaders through wgpu on the chosen adapter.
pub struct Gpu {
    engine: Arc<Engine>,
}

impl Gpu {
    /// Open the adapter whose name contains `name` (any adapter, software included), or the
    /// first hardware adapter when `name` is `None` and `hardware_only`, or else the first one.
    pub fn open(name: Option<&str>, hardware_only: bool) -> Result<Gpu> {
        let fail = |msg: String| Error::Backend { backend: "gpu".into(), msg };
        let inst = instance();
        let all = pollster::block_on(inst.enumerate_adapters(wgpu::Backends::all()));
        let mut candidates: Vec<wgpu::Adapter> = all
            .into_iter()
            .filter(|a| {
                let info = a.get_info();
                match name {
                    Some(n) => info.name.to_lowercase().contains(&n.to_lowercase()),
                    None => !hardware_only || is_hardware(&info),
                }
            })
            .collect();
        // Prefer hardware, then discrete GPUs.
        candidates.sort_by_key(|a| {
            let t = a.get_info().device_type;
            match t {
                wgpu::DeviceType::DiscreteGpu => 0,
                wgpu::DeviceType::IntegratedGpu | wgpu::DeviceType::VirtualGpu => 1,
                wgpu::DeviceType::Other => 2,
                wgpu::DeviceType::Cpu => 3,
            }
        });
        let adapter = candidates.into_iter().next().ok_or_else(|| {
            let seen: Vec<String> = adapters().iter().map(|i| format!("{} ({:?})", i.name, i.device_type)).collect();
            fail(match name {
                Some(n) => format!("no adapter named like '{n}' (found: {})", if seen.is_empty() { "none".into() } else { seen.join(", ") }),
                None => "no GPU adapter found (install a Vulkan driver; for a software one: apt-get install mesa-vulkan-drivers)".into(),
            })
        })?;
        Ok(Gpu { engine: Arc::new(Engine::new(adapter).map_err(fail)?) })
    }

    /// The adapter's name, backend and type.
    pub fn adapter(&self) -> String {
        let i = &self.engine.info;
        format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type)
    }
}

impl Backend for Gpu {
    fn name(&self) -> &'static str {
        "gpu"
    }

    fn tile_words(&self) -> u64 {
        self.engine.max_words * 4
    }

    fn prepare<'a>(&self, model: ModelRef<'a>) -> Result<Box<dyn Filler + 'a>> {
        match model {
            ModelRef::Plane(problem) => Ok(Box::new(GpuFiller::new(self.engine.clone(), problem)?)),
            ModelRef::Space(problem) => Ok(Box::new(solid::SolidGpuFiller::new(self.engine.clone(), problem)?)),
        }
    }
}
