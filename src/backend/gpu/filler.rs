//! One problem on the GPU: its uploads, the per-sub-tile parameters and the schedule that keeps
//! two sub-tiles in flight; unsure bits go to the reference ([`crate::backend::resolve_unsure`]).

use super::engine::Engine;
use super::slot::{binomial_table, pipelined, Slot, Tile, TARGETED, UNLOADED, WITNESSED};
use crate::backend::shared::{BAND, CERT_WORDS, WORKGROUP};
use crate::backend::tables::Tables;
use crate::backend::Filler;
use crate::index::{Binomials, MapId, MapKind, MAX_K};
use crate::model::{AdhesionModel, Problem};
use crate::{Error, Result};
use std::sync::{Arc, Mutex};
use std::time::Instant;
use wgpu::util::DeviceExt;

/// GPU buffers of one problem, plus two in-flight slots.
pub(super) struct GpuFiller<'a> {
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

/// Where the time went, for `gaitmap bench`.
#[derive(Default, Debug, Clone, serde::Serialize)]
pub(super) struct Stats {
    pub(super) upload_s: f64,
    pub(super) kernel_s: f64,
    pub(super) readback_s: f64,
    pub(super) resolve_s: f64,
    /// Wall time inside `fill`: less than kernel + readback + resolve when the two slots
    /// overlap (the GPU runs sub-tile i + 1 while the CPU resolves sub-tile i).
    pub(super) fill_s: f64,
    pub(super) unsure: u64,
    pub(super) sub_tiles: u64,
}

impl Stats {
    /// `bench`'s view: the times and counts, with the adapter.
    pub(super) fn report(&self, engine: &Engine) -> Option<serde_json::Value> {
        let mut v = serde_json::to_value(self).ok()?;
        v["adapter"] = format!("{} ({:?})", engine.info.name, engine.info.device_type).into();
        v["timestamps"] = engine.timestamps.into();
        Some(v)
    }

    /// One sub-tile's readback, and `unsure` bits resolved on the CPU in `resolve_s`.
    pub(super) fn record(&mut self, back: &super::slot::Readback, resolve_s: f64, unsure: u64) {
        self.readback_s += back.readback_s;
        self.kernel_s += back.kernel_s;
        self.resolve_s += resolve_s;
        self.unsure += unsure;
        self.sub_tiles += 1;
    }
}

/// The kernels' uniform parameters; `tests::params_layout_matches_the_shader` checks the
/// layout against the shader's `struct Params`.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct Params {
    tile: Tile,
    pull_off: f32,
    band: f32,
    pad: [f32; 2],
    wext: [f32; 4],
}

impl<'a> GpuFiller<'a> {
    pub(super) fn new(engine: Arc<Engine>, problem: &'a Problem) -> Result<Self> {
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
        let (compat, stride) = crate::backend::compat_matrix(problem)?;
        let binomials = Binomials::new(n);
        let binom = binomial_table(&binomials);
        let certs = (0..=2 * MAX_K)
            .map(|m| (m >= 2).then(|| init("certificates", bytemuck::cast_slice(&encode(&Tables::new(m))))))
            .collect();
        let filler = GpuFiller {
            contacts: init("contacts", bytemuck::cast_slice(&contacts)),
            compat: init("compatibility", bytemuck::cast_slice(&compat)),
            binom: init("binomials", bytemuck::cast_slice(&binom)),
            certs,
            stride: stride as u32,
            slots: Mutex::new((0..2).map(|_| Slot::new(&engine, std::mem::size_of::<Params>() as u64)).collect()),
            stats: Mutex::new(Stats { upload_s: t0.elapsed().as_secs_f64(), ..Default::default() }),
            binomials,
            engine,
            problem,
        };
        filler.engine.check().map_err(|msg| Error::Backend { backend: "gpu".into(), msg })?;
        Ok(filler)
    }

    /// Workgroups for a sub-tile of `words` words: one thread per word.
    fn groups(words: u64) -> u32 {
        (words as u32).div_ceil(WORKGROUP)
    }

    fn params(&self, id: MapId, first_bit: u64, words: u64) -> Params {
        let p = self.problem;
        let load = if p.params.unloaded() {
            UNLOADED
        } else if p.params.witnessed() {
            WITNESSED
        } else {
            TARGETED
        };
        let exact = p.params.adhesion_model == AdhesionModel::Exact;
        let sub_tile = (first_bit, words, Self::groups(words));
        let w = p.wext;
        Params {
            tile: Tile::new(&self.engine, &self.binomials, id, sub_tile, self.stride, load, exact),
            pull_off: p.params.pull_off as f32,
            band: BAND,
            pad: [0.0; 2],
            wext: [w.x as f32, w.y as f32, w.z as f32, p.wext_norm as f32],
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
            return crate::backend::fill_singles(self.problem, first_word, out);
        }
        let start = Instant::now();
        let slots = self.slots.lock().expect("slots");
        let e = &self.engine;
        let pipeline = if id.kind == MapKind::Equilibrium { &e.equilibrium } else { &e.regrasp };
        let m = match id.kind {
            MapKind::Equilibrium => 2 * id.k,
            MapKind::Regrasp => 2 * (id.k - 1),
        };
        let certs = self.certs[m].as_ref().expect("m ≥ 2");
        let submit = |slot: &Slot, first_bit: u64, words: u64| {
            let params = self.params(id, first_bit, words);
            let inputs = [&self.contacts, &self.compat, &self.binom, certs];
            let grid = (Self::groups(words), params.tile.dispatch_x);
            slot.submit(e, pipeline, bytemuck::bytes_of(&params), inputs, words, grid)
        };
        let collect = |slot: &Slot, done, first_bit: u64, out: &mut [u32]| {
            let back = slot.read(e, done, out)?;
            let t1 = Instant::now();
            let count = crate::backend::resolve_unsure(self.problem, &self.binomials, id, first_bit, &back.unsure, out);
            let mut s = self.stats.lock().expect("stats");
            s.record(&back, t1.elapsed().as_secs_f64(), count);
            Ok(())
        };
        pipelined(&slots, out, e.max_words as usize, first_word, submit, collect)?;
        self.stats.lock().expect("stats").fill_s += start.elapsed().as_secs_f64();
        // Bits past the end of the map stay zero (the kernel never sets them).
        Ok(())
    }

    fn report(&self) -> Option<serde_json::Value> {
        self.stats.lock().expect("stats").report(&self.engine)
    }
}

#[cfg(test)]
mod tests {
    use super::super::slot::tests::assert_layout;
    use super::Params;
    use std::mem::offset_of;

    /// The Rust `Params` and the shader's `struct Params` have the same fields at the same
    /// offsets, read from the parsed shader.
    #[test]
    fn params_layout_matches_the_shader() {
        let rust = [
            ("tile", offset_of!(Params, tile)),
            ("pull_off", offset_of!(Params, pull_off)),
            ("band", offset_of!(Params, band)),
            ("pad0", offset_of!(Params, pad)),
            ("pad1", offset_of!(Params, pad) + 4),
            ("wext", offset_of!(Params, wext)),
        ];
        assert_layout(&super::super::shader_source(), "Params", &rust, std::mem::size_of::<Params>());
    }
}

/// `balance_target` in shaders/maps.wgsl is the f32 twin of [`crate::model::decide::Load`]:
/// run on the device for random pulls and loads, it returns b/|b| of the f64 target within f32
/// rounding, and gives up as "too close to zero" only where |b| is within its band of zero.
#[cfg(test)]
mod twin {
    use super::Params;
    use crate::model::{decide, shape::Shape, AdhesionModel, Params as Physics, Problem};
    use wgpu::util::DeviceExt;

    const ENTRY: &str = r"
@group(0) @binding(7) var<storage, read_write> twin_out: array<vec4<f32>>;
@compute @workgroup_size(1)
fn target_twin(@builtin(global_invocation_id) gid: vec3<u32>) {
    let c = contacts[gid.x];
    twin_out[gid.x] = balance_target(c.push.xyz, c.push.w);
}
";

    /// The shader's `balance_target` of each (sum, mag) under `p`'s load.
    fn on_device(gpu: &super::super::Gpu, p: &Problem, inputs: &[([f64; 3], f64)]) -> Vec<[f32; 4]> {
        let e = &gpu.engine;
        let d = &e.device;
        let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("twin"),
            source: wgpu::ShaderSource::Wgsl((super::super::shader_source() + ENTRY).into()),
        });
        let pipeline = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("twin"),
            layout: None,
            module: &module,
            entry_point: Some("target_twin"),
            compilation_options: Default::default(),
            cache: None,
        });
        let w = p.wext;
        let params = Params {
            pull_off: p.params.pull_off as f32,
            band: crate::backend::shared::BAND,
            wext: [w.x as f32, w.y as f32, w.z as f32, p.wext_norm as f32],
            ..bytemuck::Zeroable::zeroed()
        };
        let contacts: Vec<f32> = inputs
            .iter()
            .flat_map(|(s, m)| [[0.0; 4], [0.0; 4], [s[0] as f32, s[1] as f32, s[2] as f32, *m as f32]])
            .flatten()
            .collect();
        let init = |label, contents: &[u8], usage| {
            d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
        };
        let uniform = init("params", bytemuck::bytes_of(&params), wgpu::BufferUsages::UNIFORM);
        let input = init("pulls", bytemuck::cast_slice(&contacts), wgpu::BufferUsages::STORAGE);
        let bytes = (inputs.len() * 16) as u64;
        let buf = |label, usage| {
            d.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: bytes,
                usage,
                mapped_at_creation: false,
            })
        };
        let out = buf("twin", wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC);
        let staging = buf("staging", wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST);
        let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("twin"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[(0, &uniform), (1, &input), (7, &out)]
                .map(|(binding, b)| wgpu::BindGroupEntry { binding, resource: b.as_entire_binding() }),
        });
        let mut enc = d.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(inputs.len() as u32, 1, 1);
        }
        enc.copy_buffer_to_buffer(&out, 0, &staging, 0, bytes);
        let done = e.queue.submit([enc.finish()]);
        staging.slice(..).map_async(wgpu::MapMode::Read, |r| r.expect("readback"));
        d.poll(wgpu::PollType::Wait { submission_index: Some(done), timeout: None }).expect("device");
        let data = staging.slice(..).get_mapped_range().expect("mapped");
        bytemuck::cast_slice(&data).to_vec()
    }

    #[test]
    fn balance_target_is_the_twin_of_the_model() {
        let gpu = match super::super::Gpu::open(None, false) {
            Ok(g) => g,
            Err(e) if std::env::var_os("GAITMAP_REQUIRE_GPU").is_some() => panic!("GAITMAP_REQUIRE_GPU is set but {e}"),
            Err(e) => return eprintln!("\n*** SKIPPING GPU TEST: {e} ***\n"),
        };
        let contacts = Shape::parse("circle:50").unwrap().sample(12, 5.0).unwrap();
        let mut rng = 0x2545f4914f6cdd1du64;
        let mut uniform = move || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut decided, mut gave_up) = (0, 0);
        for (pull_off, wext) in [(0.5, [0.0; 3]), (2.0, [0.3, -1.0, 4.0]), (0.0, [1.0, 0.5, -20.0])] {
            let physics = Physics { mu: 0.3, pull_off, adhesion_model: AdhesionModel::Exact, wext, radius: 5.0 };
            let p = Problem::new(&contacts, physics);
            let mut inputs: Vec<([f64; 3], f64)> = (0..300)
                .map(|_| {
                    let s = [0, 1, 2].map(|_| 6.0 * uniform() - 3.0);
                    (s, (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt() + 2.0 * uniform())
                })
                .collect();
            if pull_off > 0.0 {
                // Pulls that (nearly) cancel the external wrench: b at and around zero.
                for j in 0..40 {
                    let near = 1.0 + (j as f64 - 20.0) * 1e-6;
                    let s = [0, 1, 2].map(|c| p.wext[c] / pull_off * near);
                    inputs.push((s, 3.0));
                }
            }
            for ((sum, mag), got) in inputs.iter().zip(on_device(&gpu, &p, &inputs)) {
                let (b, scale) = decide::Load::of(&p).target(*sum, *mag);
                let nb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
                if got[3] == 0.0 {
                    gave_up += 1;
                    // The device's own |b| carries f32 rounding: allow twice its threshold.
                    let limit = 2.0 * crate::backend::shared::GPU_ZERO_TARGET as f64 * scale;
                    assert!(nb <= limit, "gave up on |b| = {nb:e} (scale {scale:e})");
                } else {
                    decided += 1;
                    assert!(got[3] > 0.0 && got[3] <= 1.0, "band factor {}", got[3]);
                    let err = (0..3).map(|c| (got[c] as f64 - b[c] / nb).abs()).fold(0.0, f64::max);
                    assert!(err <= 1e-4 * scale / nb + 1e-5, "b̂ off by {err:e} for |b| = {nb:e}");
                }
            }
        }
        assert!(decided > 800 && gave_up > 0, "{decided} decided, {gave_up} given up");
    }
}
