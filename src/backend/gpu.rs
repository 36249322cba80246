//! The GPU backend: WGSL compute shaders (`shaders/`) through wgpu. Every wgpu call of the
//! project lives in this module.
//!
//! One thread fills one output word and a word of "unsure" flags; unsure tuples are decided on
//! the CPU by the reference, so the maps are the reference's bits. A tile is split into
//! sub-tiles that respect the adapter's buffer limits; sub-tile i+1 is computing while sub-tile
//! i is read back and resolved (two sets of buffers), so memory on both sides stays at two
//! sub-tiles whatever the map size.

use super::shared::{BAND, CERT_WORDS, WORKGROUP};
use super::tables::Tables;
use super::{Backend, Filler};
use crate::index::{ones, Binomials, MapId, MapKind, MAX_K};
use crate::model::{decide, AdhesionModel, Problem};
use crate::{Error, Result};
use std::sync::{Arc, Mutex};
use std::time::Instant;
use wgpu::util::DeviceExt;

/// The shader source: the constants shared with Rust, the shared pieces, then the map
/// kernels.
pub fn shader_source() -> String {
    [
        &super::shared::wgsl_prelude(),
        include_str!("../../shaders/shared/u64.wgsl"),
        include_str!("../../shaders/shared/certify.wgsl"),
        include_str!("../../shaders/maps.wgsl"),
    ]
    .concat()
}

/// Largest sub-tile in words (further capped by the adapter's limits).
const SUB_TILE_WORDS: u64 = 1 << 20;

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

struct Engine {
    device: wgpu::Device,
    queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    layout: wgpu::BindGroupLayout,
    equilibrium: wgpu::ComputePipeline,
    regrasp: wgpu::ComputePipeline,
    timestamps: bool,
    max_words: u64,
    errors: Arc<Mutex<Vec<String>>>,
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

impl Engine {
    fn new(adapter: wgpu::Adapter) -> std::result::Result<Engine, String> {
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
        let pipeline = |entry: &str| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: Some(&pipeline_layout),
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        let (equilibrium, regrasp) = (pipeline("equilibrium"), pipeline("regrasp"));
        let binding = limits.max_storage_buffer_binding_size;
        let max_words = SUB_TILE_WORDS
            .min(binding / 4)
            .min(limits.max_buffer_size / 8)
            .min(limits.max_compute_workgroups_per_dimension as u64 * WORKGROUP as u64 * 64);
        let engine = Engine { device, queue, info, layout, equilibrium, regrasp, timestamps, max_words, errors };
        engine.check()?;
        Ok(engine)
    }

    fn check(&self) -> std::result::Result<(), String> {
        let mut e = self.errors.lock().expect("error sink");
        if e.is_empty() {
            Ok(())
        } else {
            Err(e.drain(..).collect::<Vec<_>>().join("; "))
        }
    }
}

impl Backend for Gpu {
    fn name(&self) -> &'static str {
        "gpu"
    }

    fn tile_words(&self) -> u64 {
        self.engine.max_words * 4
    }

    fn prepare<'a>(&self, problem: &'a Problem) -> Result<Box<dyn Filler + 'a>> {
        Ok(Box::new(GpuFiller::new(self.engine.clone(), problem)?))
    }
}

/// GPU buffers of one problem, plus two in-flight slots.
struct GpuFiller<'a> {
    engine: Arc<Engine>,
    problem: &'a Problem,
    binomials: Binomials,
    contacts: wgpu::Buffer,
    compat: wgpu::Buffer,
    binom: wgpu::Buffer,
    certs: Vec<Option<wgpu::Buffer>>,
    stride: u32,
    slots: Mutex<Vec<Slot>>,
    stats: Mutex<Stats>,
}

/// Buffers for one sub-tile in flight.
struct Slot {
    params: wgpu::Buffer,
    bits: wgpu::Buffer,
    unsure: wgpu::Buffer,
    staging: wgpu::Buffer,
    queries: Option<(wgpu::QuerySet, wgpu::Buffer)>,
}

/// Where the time went, for `gaitmap bench`.
#[derive(Default, Debug, Clone, serde::Serialize)]
struct Stats {
    upload_s: f64,
    kernel_s: f64,
    readback_s: f64,
    resolve_s: f64,
    /// Wall time inside `fill`: less than kernel + readback + resolve when the two slots
    /// overlap (the GPU runs sub-tile i + 1 while the CPU resolves sub-tile i).
    fill_s: f64,
    unsure: u64,
    sub_tiles: u64,
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Params {
    n: u32,
    k: u32,
    words: u32,
    unloaded: u32,
    start: [u32; 2],
    rho0: u32,
    stride: u32,
    bits_left: [u32; 2],
    exact: u32,
    dispatch_x: u32,
    pull_off: f32,
    band: f32,
    pad: [f32; 2],
    wext: [f32; 4],
}

fn split(v: u64) -> [u32; 2] {
    [v as u32, (v >> 32) as u32]
}

impl<'a> GpuFiller<'a> {
    fn new(engine: Arc<Engine>, problem: &'a Problem) -> Result<Self> {
        let t0 = Instant::now();
        let device = &engine.device;
        let n = problem.n();
        let init = |label: &str, contents: &[u8]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: wgpu::BufferUsages::STORAGE,
            })
        };
        let contacts: Vec<f32> = problem
            .records
            .iter()
            .flat_map(|r| {
                let (p, m, g) = (r.edges[0], r.edges[1], r.push);
                [p.x, p.y, p.z, 0.0, m.x, m.y, m.z, 0.0, g.x, g.y, g.z, r.push_norm].map(|v| v as f32)
            })
            .collect();
        let (compat, stride) = super::compat_matrix(problem);
        let binomials = Binomials::new(n);
        let binom: Vec<u32> =
            (0..=n).flat_map(|i| (0..=MAX_K).flat_map(|j| split(binomials.c(i, j))).collect::<Vec<_>>()).collect();
        let certs = (0..=2 * MAX_K)
            .map(|m| (m >= 2).then(|| init("certificates", bytemuck::cast_slice(&encode(&Tables::new(m))))))
            .collect();
        let filler = GpuFiller {
            contacts: init("contacts", bytemuck::cast_slice(&contacts)),
            compat: init("compatibility", bytemuck::cast_slice(&compat)),
            binom: init("binomials", bytemuck::cast_slice(&binom)),
            certs,
            stride: stride as u32,
            slots: Mutex::new((0..2).map(|_| Slot::new(&engine)).collect()),
            stats: Mutex::new(Stats { upload_s: t0.elapsed().as_secs_f64(), ..Default::default() }),
            binomials,
            engine,
            problem,
        };
        filler.engine.check().map_err(|msg| Error::Backend { backend: "gpu".into(), msg })?;
        Ok(filler)
    }

    fn params(&self, id: MapId, first_bit: u64, words: u64) -> Params {
        let p = self.problem;
        let n = p.n() as u64;
        let bit_count = id.bit_count(p.n()).expect("checked");
        let (start, rho0) = match id.kind {
            MapKind::Equilibrium => (first_bit, 0),
            MapKind::Regrasp => self.binomials.split_regrasp_bit(first_bit),
        };
        let groups = (words as u32).div_ceil(WORKGROUP);
        let dispatch_x = groups.min(self.engine.device.limits().max_compute_workgroups_per_dimension);
        let w = p.wext;
        Params {
            n: n as u32,
            k: id.k as u32,
            words: words as u32,
            unloaded: p.params.unloaded() as u32,
            start: split(start),
            rho0,
            stride: self.stride,
            bits_left: split(bit_count - first_bit),
            exact: (p.params.adhesion_model == AdhesionModel::Exact) as u32,
            dispatch_x,
            pull_off: p.params.pull_off as f32,
            band: BAND,
            pad: [0.0; 2],
            wext: [w.x as f32, w.y as f32, w.z as f32, p.wext_norm as f32],
        }
    }

    /// Record and submit one sub-tile into `slot`; the index is what [`Self::collect`] waits on.
    fn submit(&self, slot: &Slot, id: MapId, first_bit: u64, words: u64) -> wgpu::SubmissionIndex {
        let e = &self.engine;
        let params = self.params(id, first_bit, words);
        e.queue.write_buffer(&slot.params, 0, bytemuck::bytes_of(&params));
        let m = match id.kind {
            MapKind::Equilibrium => 2 * id.k,
            MapKind::Regrasp => 2 * (id.k - 1),
        };
        let certs = self.certs[m].as_ref().expect("m ≥ 2");
        let buffers = [&slot.params, &self.contacts, &self.compat, &self.binom, certs, &slot.bits, &slot.unsure];
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry { binding: i as u32, resource: b.as_entire_binding() })
            .collect();
        let bind = e.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("maps"),
            layout: &e.layout,
            entries: &entries,
        });
        let mut enc = e.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("tile") });
        {
            let timestamp_writes = slot.queries.as_ref().map(|(q, _)| wgpu::ComputePassTimestampWrites {
                query_set: q,
                beginning_of_pass_write_index: Some(0),
                end_of_pass_write_index: Some(1),
            });
            let mut pass =
                enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("maps"), timestamp_writes });
            pass.set_pipeline(if id.kind == MapKind::Equilibrium { &e.equilibrium } else { &e.regrasp });
            pass.set_bind_group(0, &bind, &[]);
            let groups = (words as u32).div_ceil(WORKGROUP);
            pass.dispatch_workgroups(params.dispatch_x, groups.div_ceil(params.dispatch_x), 1);
        }
        let bytes = words * 4;
        enc.copy_buffer_to_buffer(&slot.bits, 0, &slot.staging, 0, bytes);
        enc.copy_buffer_to_buffer(&slot.unsure, 0, &slot.staging, bytes, bytes);
        if let Some((q, resolve)) = &slot.queries {
            enc.resolve_query_set(q, 0..2, resolve, 0);
            enc.copy_buffer_to_buffer(resolve, 0, &slot.staging, 2 * bytes, 16);
        }
        e.queue.submit([enc.finish()])
    }

    /// Wait for submission `done` of `slot` only (not for later ones, which keep the GPU
    /// busy meanwhile), copy its bits into `out`, and resolve the unsure ones on the CPU.
    fn collect(
        &self,
        slot: &Slot,
        done: wgpu::SubmissionIndex,
        id: MapId,
        first_bit: u64,
        out: &mut [u32],
    ) -> Result<()> {
        let e = &self.engine;
        let t0 = Instant::now();
        let words = out.len() as u64;
        let span = 2 * words * 4 + if slot.queries.is_some() { 16 } else { 0 };
        let slice = slot.staging.slice(0..span);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        e.device
            .poll(wgpu::PollType::Wait { submission_index: Some(done), timeout: None })
            .map_err(|err| Error::Backend { backend: "gpu".into(), msg: err.to_string() })?;
        let mapped = rx.recv().ok().and_then(|r| r.ok());
        e.check().map_err(|msg| Error::Backend { backend: "gpu".into(), msg })?;
        if mapped.is_none() {
            return Err(Error::Backend { backend: "gpu".into(), msg: "reading results back failed".into() });
        }
        let mut unsure = vec![0u32; out.len()];
        let mut kernel = 0.0;
        {
            let data = slice
                .get_mapped_range()
                .map_err(|err| Error::Backend { backend: "gpu".into(), msg: err.to_string() })?;
            let all: &[u32] = bytemuck::cast_slice(&data);
            out.copy_from_slice(&all[..out.len()]);
            unsure.copy_from_slice(&all[out.len()..2 * out.len()]);
            if slot.queries.is_some() {
                let ts: &[u64] = bytemuck::cast_slice(&data[(2 * words * 4) as usize..]);
                kernel = ts[1].saturating_sub(ts[0]) as f64 * e.queue.get_timestamp_period() as f64 * 1e-9;
            }
        }
        slot.staging.unmap();
        let readback = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let count = self.resolve(id, first_bit, out, &unsure);
        let mut s = self.stats.lock().expect("stats");
        s.readback_s += readback;
        s.kernel_s += kernel;
        s.resolve_s += t1.elapsed().as_secs_f64();
        s.unsure += count;
        s.sub_tiles += 1;
        Ok(())
    }

    /// Decide every unsure bit with the reference; returns how many there were.
    fn resolve(&self, id: MapId, first_bit: u64, out: &mut [u32], unsure: &[u32]) -> u64 {
        let p = self.problem;
        let mut count = 0;
        let mut t = [0u32; MAX_K];
        for (w, &word) in unsure.iter().enumerate() {
            for l in ones(word) {
                count += 1;
                let bit = first_bit + w as u64 * 32 + l as u64;
                self.binomials.tuple_of(id, bit, &mut t[..id.k]);
                let member = decide::member(p, id, &t[..id.k]);
                if member {
                    out[w] |= 1 << l;
                } else {
                    out[w] &= !(1 << l);
                }
            }
        }
        count
    }
}

impl Slot {
    fn new(e: &Engine) -> Slot {
        let d = &e.device;
        let words = e.max_words;
        let buf = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            d.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage, mapped_at_creation: false })
        };
        let out = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC;
        let queries = e.timestamps.then(|| {
            let q = d.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("kernel time"),
                ty: wgpu::QueryType::Timestamp,
                count: 2,
            });
            (q, buf("timestamps", 256, wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC))
        });
        Slot {
            params: buf(
                "params",
                std::mem::size_of::<Params>() as u64,
                wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            ),
            bits: buf("bits", words * 4, out),
            unsure: buf("unsure", words * 4, out),
            staging: buf("staging", words * 8 + 16, wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST),
            queries,
        }
    }
}

/// Certificate tables in the shader's layout (see shaders/shared/certify.wgsl).
fn encode(t: &Tables) -> Vec<u32> {
    let entry = |pos: &[u16], neg: &[u16]| -> Vec<u32> {
        pos.iter().map(|&i| i as u32).chain(neg.iter().map(|&i| i as u32 | 0x8000)).collect()
    };
    let lists: [Vec<(u32, Vec<u32>)>; 4] = [
        t.hull_member.iter().map(|c| (0, entry(&c.pos, &c.neg))).collect(),
        t.hull_outside.iter().map(|(p, c)| (*p as u32, entry(&c.pos, &c.neg))).collect(),
        t.cone_member.iter().map(|c| (0, entry(&c.pos, &c.neg))).collect(),
        t.cone_outside.iter().map(|c| (0, entry(&c.pos, &c.neg))).collect(),
    ];
    let mut header = Vec::new();
    let mut body = Vec::new();
    let mut at = 8;
    for list in &lists {
        header.extend([at as u32, list.len() as u32]);
        for (pair, e) in list {
            let mut w = vec![e.len() as u32, *pair];
            w.extend(e);
            w.resize(CERT_WORDS, 0);
            body.extend(w);
        }
        at += list.len() * CERT_WORDS;
    }
    header.extend(body);
    if header.len() == 8 {
        header.push(0); // never bind an empty tail
    }
    header
}

impl Filler for GpuFiller<'_> {
    fn fill(&self, id: MapId, first_word: u64, out: &mut [u32]) -> Result<()> {
        if id == MapId::m(1) {
            return super::fill_singles(self.problem, first_word, out);
        }
        let start = Instant::now();
        let slots = self.slots.lock().expect("slots");
        let sub = self.engine.max_words as usize;
        let chunks: Vec<(usize, usize)> = (0..out.len()).step_by(sub).map(|s| (s, (s + sub).min(out.len()))).collect();
        let bit_of = |s: usize| (first_word + s as u64) * 32;
        let mut pending: Option<(usize, wgpu::SubmissionIndex)> = None;
        for (i, &(s, e)) in chunks.iter().enumerate() {
            let done = self.submit(&slots[i % 2], id, bit_of(s), (e - s) as u64);
            if let Some((prev, idx)) = pending.replace((i, done)) {
                let (ps, pe) = chunks[prev];
                self.collect(&slots[prev % 2], idx, id, bit_of(ps), &mut out[ps..pe])?;
            }
        }
        if let Some((last, idx)) = pending {
            let (s, e) = chunks[last];
            self.collect(&slots[last % 2], idx, id, bit_of(s), &mut out[s..e])?;
        }
        self.stats.lock().expect("stats").fill_s += start.elapsed().as_secs_f64();
        // Bits past the end of the map stay zero (the kernel never sets them).
        Ok(())
    }

    fn report(&self) -> Option<serde_json::Value> {
        let s = self.stats.lock().expect("stats").clone();
        let mut v = serde_json::to_value(s).ok()?;
        v["adapter"] = format!("{} ({:?})", self.engine.info.name, self.engine.info.device_type).into();
        v["timestamps"] = self.engine.timestamps.into();
        Some(v)
    }
}

#[cfg(test)]
mod tests {
    use super::Params;
    use std::mem::offset_of;
    use wgpu::naga;

    /// The Rust `Params` and the shader's `struct Params` have the same fields at the same
    /// offsets, read from the parsed shader.
    #[test]
    fn params_layout_matches_the_shader() {
        let module = naga::front::wgsl::parse_str(&super::shader_source()).expect("shader parses");
        let (members, span) = module
            .types
            .iter()
            .find_map(|(_, t)| match &t.inner {
                naga::TypeInner::Struct { members, span } if t.name.as_deref() == Some("Params") => {
                    Some((members.clone(), *span))
                }
                _ => None,
            })
            .expect("struct Params in the shader");
        let rust = [
            ("n", offset_of!(Params, n)),
            ("k", offset_of!(Params, k)),
            ("words", offset_of!(Params, words)),
            ("unloaded", offset_of!(Params, unloaded)),
            ("start", offset_of!(Params, start)),
            ("rho0", offset_of!(Params, rho0)),
            ("stride", offset_of!(Params, stride)),
            ("bits_left", offset_of!(Params, bits_left)),
            ("exact", offset_of!(Params, exact)),
            ("dispatch_x", offset_of!(Params, dispatch_x)),
            ("pull_off", offset_of!(Params, pull_off)),
            ("band", offset_of!(Params, band)),
            ("pad0", offset_of!(Params, pad)),
            ("pad1", offset_of!(Params, pad) + 4),
            ("wext", offset_of!(Params, wext)),
        ];
        let shader: Vec<(String, usize)> =
            members.iter().map(|m| (m.name.clone().unwrap_or_default(), m.offset as usize)).collect();
        let rust: Vec<(String, usize)> = rust.iter().map(|(n, o)| (n.to_string(), *o)).collect();
        assert_eq!(shader, rust);
        assert_eq!(span as usize, std::mem::size_of::<Params>());
    }
}
