//! Solids on the GPU (shaders/solid.wgsl): the kernels decide what a certificate of "no" or
//! the adhesion witness can, and the rest goes to the CPU, which decides it with the CPU
//! backend's own rules ([`SolidDecider`], the reference's answers); so the bits are the
//! reference's.

use super::engine::Engine;
use super::filler::Stats;
use super::slot::{binomial_table, pipelined, Slot, Tile, TARGETED, UNLOADED, WITNESSED};
use crate::backend::cpu::solid::{report, Chunk, Counts, SolidDecider};
use crate::backend::shared::WORKGROUP;
use crate::backend::Filler;
use crate::index::{ones, MapId, MapKind, MAX_K};
use crate::model::solid::{Load, SolidProblem};
use crate::model::AdhesionModel;
use crate::{Error, Result};
use rayon::prelude::*;
use std::sync::{Arc, Mutex};
use std::time::Instant;
use wgpu::util::DeviceExt;

/// The solid kernels' uniform parameters; `tests::params_layout_matches_the_shader` checks the
/// layout against the shader's `struct Params`.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Params {
    tile: Tile,
    edges: u32,
    pull_off: f32,
    wext_norm: f32,
    pad: f32,
    wext_f: [f32; 4],
    wext_t: [f32; 4],
}

/// Words per parallel chunk when the CPU decides the unsure bits.
const RESOLVE_WORDS: usize = 64;

/// GPU buffers of one solid, two in-flight slots, and the CPU's decider for unsure bits.
pub(super) struct SolidGpuFiller<'a> {
    engine: Arc<Engine>,
    decider: SolidDecider<'a>,
    edges: wgpu::Buffer,
    pushes: wgpu::Buffer,
    compat: wgpu::Buffer,
    binom: wgpu::Buffer,
    per_contact: u32,
    stride: u32,
    slots: Mutex<Vec<Slot>>,
    stats: Mutex<Stats>,
    counts: Mutex<Counts>,
}

impl<'a> SolidGpuFiller<'a> {
    pub(super) fn new(engine: Arc<Engine>, problem: &'a SolidProblem) -> Result<Self> {
        let t0 = Instant::now();
        let decider = SolidDecider::new(problem)?;
        let edge_bytes = problem.records.len() as u64 * problem.edges_per_contact() as u64 * 24;
        let limit = engine.device.limits().max_storage_buffer_binding_size;
        if edge_bytes > limit {
            return Err(Error::param(
                "--samples",
                format!(
                    "{} contacts need {} of edge wrenches on the GPU; this adapter binds at most {} (use fewer \
                     contacts, fewer --cone-edges, or --backend cpu)",
                    problem.records.len(),
                    indicatif::HumanBytes(edge_bytes),
                    indicatif::HumanBytes(limit)
                ),
            ));
        }
        let init = |label: &str, contents: &[u8]| {
            engine.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: wgpu::BufferUsages::STORAGE,
            })
        };
        let edges: Vec<f32> =
            problem.records.iter().flat_map(|r| r.edges.iter().flat_map(|g| g.iter().map(|&v| v as f32))).collect();
        let pushes: Vec<f32> = problem
            .records
            .iter()
            .flat_map(|r| {
                let g = r.push;
                [g[0], g[1], g[2], g.norm(), g[3], g[4], g[5], 0.0].map(|v| v as f32)
            })
            .collect();
        let (compat, stride) = decider.compat_matrix();
        let filler = SolidGpuFiller {
            edges: init("edges", bytemuck::cast_slice(&edges)),
            pushes: init("pushes", bytemuck::cast_slice(&pushes)),
            compat: init("compatibility", bytemuck::cast_slice(compat)),
            binom: init("binomials", bytemuck::cast_slice(&binomial_table(&decider.binomials))),
            per_contact: problem.edges_per_contact() as u32,
            stride: stride as u32,
            slots: Mutex::new((0..2).map(|_| Slot::new(&engine, std::mem::size_of::<Params>() as u64)).collect()),
            stats: Mutex::new(Stats { upload_s: t0.elapsed().as_secs_f64(), ..Default::default() }),
            counts: Default::default(),
            decider,
            engine,
        };
        filler.engine.check().map_err(|msg| Error::Backend { backend: "gpu".into(), msg })?;
        Ok(filler)
    }

    fn params(&self, id: MapId, first_bit: u64, words: u64) -> Params {
        let p = self.decider.problem;
        let load = match p.load() {
            Load::None => UNLOADED,
            Load::Witnessed => WITNESSED,
            Load::Target => TARGETED,
        };
        let exact = p.params.adhesion_model == AdhesionModel::Exact;
        let sub_tile = (first_bit, words, Self::groups(words));
        let w = p.wext.map(|v| v as f32);
        Params {
            tile: Tile::new(&self.engine, &self.decider.binomials, id, sub_tile, self.stride, load, exact),
            edges: self.per_contact,
            pull_off: p.params.pull_off as f32,
            wext_norm: p.wext.norm() as f32,
            pad: 0.0,
            wext_f: [w[0], w[1], w[2], 0.0],
            wext_t: [w[3], w[4], w[5], 0.0],
        }
    }

    /// Workgroups for a sub-tile of `words` words: one thread per bit.
    fn groups(words: u64) -> u32 {
        (words * 32).div_ceil(WORKGROUP as u64) as u32
    }

    /// Decide every bit flagged in `unsure` (words from bit `first_bit` of map `id`) on the CPU,
    /// setting or clearing it in `out`; returns how many there were.
    fn resolve(&self, id: MapId, first_bit: u64, unsure: &[u32], out: &mut [u32]) -> u64 {
        let d = &self.decider;
        let k = id.k;
        let (count, counts) = out
            .par_chunks_mut(RESOLVE_WORDS)
            .zip(unsure.par_chunks(RESOLVE_WORDS))
            .enumerate()
            .map(|(c, (words, flags))| {
                let (mut chunk, mut count) = (Chunk::default(), 0);
                let mut t = [0u32; MAX_K];
                for (w, &flag) in flags.iter().enumerate() {
                    for l in ones(flag) {
                        count += 1;
                        let bit = first_bit + ((c * RESOLVE_WORDS + w) * 32) as u64 + l as u64;
                        d.binomials.tuple_of(id, bit, &mut t[..k]);
                        let member = match id.kind {
                            MapKind::Equilibrium => d.equilibrium(&t[..k], &mut chunk),
                            MapKind::Regrasp => {
                                let (rest, rho) = t[..k].split_at(k - 1);
                                d.regrasp(rest, rho[0], &mut chunk)
                            }
                        };
                        if member {
                            words[w] |= 1 << l;
                        } else {
                            words[w] &= !(1 << l);
                        }
                    }
                }
                (count, chunk.counts)
            })
            .reduce(
                || (0, Counts::default()),
                |(a, mut ca), (b, cb)| {
                    ca.add(&cb);
                    (a + b, ca)
                },
            );
        self.counts.lock().expect("counts").add(&counts);
        count
    }
}

impl Filler for SolidGpuFiller<'_> {
    fn fill(&self, id: MapId, first_word: u64, out: &mut [u32]) -> Result<()> {
        let start = Instant::now();
        self.decider.prepare(id);
        if id.k == 1 {
            // N bits of reachability: nothing for a kernel to do.
            let bits = id.bit_count(self.decider.binomials.n()).expect("checked");
            let first = first_word * 32;
            let all: Vec<u32> = (0..out.len() as u64)
                .map(|w| {
                    let left = bits.saturating_sub(first + w * 32).min(32);
                    if left == 32 {
                        u32::MAX
                    } else {
                        (1u32 << left) - 1
                    }
                })
                .collect();
            let t1 = Instant::now();
            let count = self.resolve(id, first, &all, out);
            let mut stats = self.stats.lock().expect("stats");
            stats.resolve_s += t1.elapsed().as_secs_f64();
            stats.unsure += count;
            stats.fill_s += start.elapsed().as_secs_f64();
            return Ok(());
        }
        let slots = self.slots.lock().expect("slots");
        let e = &self.engine;
        let pipeline = if id.kind == MapKind::Equilibrium { &e.solid_equilibrium } else { &e.solid_regrasp };
        let submit = |slot: &Slot, first_bit: u64, words: u64| {
            let params = self.params(id, first_bit, words);
            let inputs = [&self.edges, &self.pushes, &self.compat, &self.binom];
            slot.submit(
                e,
                pipeline,
                bytemuck::bytes_of(&params),
                inputs,
                words,
                (Self::groups(words), params.tile.dispatch_x),
            )
        };
        let collect = |slot: &Slot, done, first_bit: u64, out: &mut [u32]| {
            let back = slot.read(e, done, out)?;
            let t1 = Instant::now();
            let count = self.resolve(id, first_bit, &back.unsure, out);
            self.stats.lock().expect("stats").record(&back, t1.elapsed().as_secs_f64(), count);
            Ok(())
        };
        pipelined(&slots, out, e.max_words as usize, first_word, submit, collect)?;
        self.stats.lock().expect("stats").fill_s += start.elapsed().as_secs_f64();
        Ok(())
    }

    /// The CPU's solid tiles ([`SolidDecider::tile_words`]): the unsure bits are decided there,
    /// and a software adapter takes about as long per bit.
    fn tile_words(&self) -> Option<u64> {
        Some(self.decider.tile_words())
    }

    fn report(&self) -> Option<serde_json::Value> {
        let mut v = self.stats.lock().expect("stats").report(&self.engine)?;
        v["cpu"] = report(&self.counts.lock().expect("counts"));
        Some(v)
    }
}

#[cfg(test)]
mod tests {
    use super::super::slot::tests::assert_layout;
    use super::Params;
    use std::mem::offset_of;

    /// The Rust `Params` and shaders/solid.wgsl's `struct Params` agree field by field.
    #[test]
    fn params_layout_matches_the_shader() {
        let rust = [
            ("tile", offset_of!(Params, tile)),
            ("edges", offset_of!(Params, edges)),
            ("pull_off", offset_of!(Params, pull_off)),
            ("wext_norm", offset_of!(Params, wext_norm)),
            ("pad", offset_of!(Params, pad)),
            ("wext_f", offset_of!(Params, wext_f)),
            ("wext_t", offset_of!(Params, wext_t)),
        ];
        assert_layout(&super::super::solid_shader_source(), "Params", &rust, std::mem::size_of::<Params>());
    }
}
