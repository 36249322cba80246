//! The device and its compute pipelines: one per adapter, shared by every problem.

use super::{shader_source, solid_shader_source};
use crate::backend::shared::WORKGROUP;
use std::sync::{Arc, Mutex};

/// Largest sub-tile in words (further capped by the adapter's limits).
const SUB_TILE_WORDS: u64 = 1 << 20;
/// The same on a software rasteriser such as lavapipe.
const SOFTWARE_SUB_TILE_WORDS: u64 = 1 << 12;

/// An open device with the map kernels compiled for it.
pub(super) struct Engine {
    pub(super) device: wgpu::Device,
    pub(super) queue: wgpu::Queue,
    pub(super) info: wgpu::AdapterInfo,
    pub(super) layout: wgpu::BindGroupLayout,
    pub(super) equilibrium: wgpu::ComputePipeline,
    pub(super) regrasp: wgpu::ComputePipeline,
    /// The solid kernels (shaders/solid.wgsl), on the same bind group layout.
    pub(super) solid_equilibrium: wgpu::ComputePipeline,
    pub(super) solid_regrasp: wgpu::ComputePipeline,
    pub(super) timestamps: bool,
    pub(super) max_words: u64,
    errors: Arc<Mutex<Vec<String>>>,
}

impl Engine {
    pub(super) fn new(adapter: wgpu::Adapter) -> std::result::Result<Engine, String> {
        let info = adapter.get_info();
        let limits = adapter.limits();
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let features = if timestamps { wgpu::Features::TIMESTAMP_QUERY } else { wgpu::Features::empty() };
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("gaitmap"),
            required_features: features,
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(|e| format!("cannot open {}: {e}", info.name))?;
        let errors = Arc::new(Mutex::new(Vec::new()));
        let sink = errors.clone();
        device
            .on_uncaptured_error(Arc::new(move |e: wgpu::Error| sink.lock().expect("error sink").push(e.to_string())));
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("maps.wgsl"),
            source: wgpu::ShaderSource::Wgsl(shader_source().into()),
        });
        let solid_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("solid.wgsl"),
            source: wgpu::ShaderSource::Wgsl(solid_shader_source().into()),
        });
        let storage = |binding: u32, read_only: bool| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let mut entries = vec![wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }];
        entries.extend((1..=4).map(|b| storage(b, true)));
        entries.extend((5..=6).map(|b| storage(b, false)));
        let layout = device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("maps"), entries: &entries });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("maps"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = |module: &wgpu::ShaderModule, entry: &str| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: Some(&pipeline_layout),
                module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        let (equilibrium, regrasp) = (pipeline(&module, "equilibrium"), pipeline(&module, "regrasp"));
        let (solid_equilibrium, solid_regrasp) =
            (pipeline(&solid_module, "equilibrium"), pipeline(&solid_module, "regrasp"));
        let binding = limits.max_storage_buffer_binding_size;
        // A software device is ~100× slower: smaller sub-tiles keep a tile (and so the wait for
        // Ctrl-C between tiles) well under a second there.
        let sub_tile = if super::is_hardware(&info) { SUB_TILE_WORDS } else { SOFTWARE_SUB_TILE_WORDS };
        let max_words = sub_tile
            .min(binding / 4)
            .min(limits.max_buffer_size / 8)
            .min(limits.max_compute_workgroups_per_dimension as u64 * WORKGROUP as u64 * 64);
        // Whole blocks of 4096 words, the unit `gaitmap bench` compares backends in.
        let max_words = (max_words / 4096).max(1) * 4096;
        let engine = Engine {
            device,
            queue,
            info,
            layout,
            equilibrium,
            regrasp,
            solid_equilibrium,
            solid_regrasp,
            timestamps,
            max_words,
            errors,
        };
        engine.check()?;
        Ok(engine)
    }

    pub(super) fn check(&self) -> std::result::Result<(), String> {
        let mut e = self.errors.lock().expect("error sink");
        if e.is_empty() {
            Ok(())
        } else {
            Err(e.drain(..).collect::<Vec<_>>().join("; "))
        }
    }
}
