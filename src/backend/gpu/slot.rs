//! One sub-tile in flight: its buffers, the recorded dispatch, and the readback that waits
//! for that submission only; and the schedule that keeps two of them busy. Shared by the
//! planar and the solid kernels, which differ only in their parameters and inputs.

use super::engine::Engine;
pub(super) use crate::backend::shared::{TARGETED, UNLOADED, WITNESSED};
use crate::index::{Binomials, MapId, MapKind, MAX_K};
use crate::{Error, Result};
use std::time::Instant;

/// What both kernels' `Params` start with: the tile's place in its map, as shaders/shared/
/// colex.wgsl's `struct Tile` declares it (the layout tests check both kernels' `Params`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct Tile {
    pub(super) n: u32,
    pub(super) k: u32,
    pub(super) words: u32,
    pub(super) load: u32,
    pub(super) start: [u32; 2],
    pub(super) rho0: u32,
    pub(super) stride: u32,
    pub(super) bits_left: [u32; 2],
    pub(super) exact: u32,
    pub(super) dispatch_x: u32,
}

impl Tile {
    /// The header of a sub-tile of map `id` of `words` words from bit `first_bit`, dispatched as
    /// `groups` workgroups; `stride` words per compatibility row, `load` one of
    /// [`crate::backend::shared`]'s `UNLOADED`, `WITNESSED` and `TARGETED`, `exact` for the exact
    /// adhesion model of D_k.
    pub(super) fn new(
        e: &Engine,
        binomials: &Binomials,
        id: MapId,
        (first_bit, words, groups): (u64, u64, u32),
        stride: u32,
        load: u32,
        exact: bool,
    ) -> Tile {
        let bit_count = id.bit_count(binomials.n()).expect("map size checked before generation");
        let (start, rho0) = match id.kind {
            MapKind::Equilibrium => (first_bit, 0),
            MapKind::Regrasp => binomials.split_regrasp_bit(first_bit),
        };
        Tile {
            n: binomials.n() as u32,
            k: id.k as u32,
            words: words as u32,
            load,
            start: split(start),
            rho0,
            stride,
            bits_left: split(bit_count - first_bit),
            exact: exact as u32,
            dispatch_x: groups.min(e.device.limits().max_compute_workgroups_per_dimension),
        }
    }
}

/// A u64 as the shaders' vec2<u32> (lo, hi).
pub(super) fn split(v: u64) -> [u32; 2] {
    [v as u32, (v >> 32) as u32]
}

/// C(i, j) for i ≤ N, j ≤ MAX_K, in the shaders' layout (at i · (MAX_K + 1) + j).
pub(super) fn binomial_table(binomials: &Binomials) -> Vec<u32> {
    (0..=binomials.n()).flat_map(|i| (0..=MAX_K).flat_map(move |j| split(binomials.c(i, j)))).collect()
}

/// Buffers for one sub-tile in flight.
pub(super) struct Slot {
    params: wgpu::Buffer,
    bits: wgpu::Buffer,
    unsure: wgpu::Buffer,
    staging: wgpu::Buffer,
    queries: Option<(wgpu::QuerySet, wgpu::Buffer)>,
}

/// What a finished sub-tile brought back besides its bits.
pub(super) struct Readback {
    /// One flag per bit the kernel left to the CPU.
    pub(super) unsure: Vec<u32>,
    /// Kernel time from the timestamp queries (0 without them).
    pub(super) kernel_s: f64,
    /// Waiting and copying.
    pub(super) readback_s: f64,
}

fn backend_error(msg: impl ToString) -> Error {
    Error::Backend { backend: "gpu".into(), msg: msg.to_string() }
}

impl Slot {
    /// Buffers for sub-tiles of up to `e.max_words` words, with a uniform of `params_bytes`.
    pub(super) fn new(e: &Engine, params_bytes: u64) -> Slot {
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
            params: buf("params", params_bytes, wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST),
            bits: buf("bits", words * 4, out),
            unsure: buf("unsure", words * 4, out),
            staging: buf("staging", words * 8 + 16, wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST),
            queries,
        }
    }

    /// Record and submit one sub-tile of `words` words: `pipeline` with `params` at binding 0,
    /// `inputs` at bindings 1–4 and this slot's bits and unsure flags at 5 and 6, as `groups`
    /// workgroups on a grid `dispatch_x` wide. The index is what [`Self::read`] waits on.
    pub(super) fn submit(
        &self,
        e: &Engine,
        pipeline: &wgpu::ComputePipeline,
        params: &[u8],
        inputs: [&wgpu::Buffer; 4],
        words: u64,
        (groups, dispatch_x): (u32, u32),
    ) -> wgpu::SubmissionIndex {
        e.queue.write_buffer(&self.params, 0, params);
        let [a, b, c, d] = inputs;
        let buffers = [&self.params, a, b, c, d, &self.bits, &self.unsure];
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
            let timestamp_writes = self.queries.as_ref().map(|(q, _)| wgpu::ComputePassTimestampWrites {
                query_set: q,
                beginning_of_pass_write_index: Some(0),
                end_of_pass_write_index: Some(1),
            });
            let mut pass =
                enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("maps"), timestamp_writes });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(dispatch_x, groups.div_ceil(dispatch_x), 1);
        }
        let bytes = words * 4;
        enc.copy_buffer_to_buffer(&self.bits, 0, &self.staging, 0, bytes);
        enc.copy_buffer_to_buffer(&self.unsure, 0, &self.staging, bytes, bytes);
        if let Some((q, resolve)) = &self.queries {
            enc.resolve_query_set(q, 0..2, resolve, 0);
            enc.copy_buffer_to_buffer(resolve, 0, &self.staging, 2 * bytes, 16);
        }
        e.queue.submit([enc.finish()])
    }

    /// Wait for submission `done` of this slot only (not for later ones, which keep the GPU
    /// busy meanwhile) and copy its bits into `out`; the unsure flags come back for the CPU.
    pub(super) fn read(&self, e: &Engine, done: wgpu::SubmissionIndex, out: &mut [u32]) -> Result<Readback> {
        let t0 = Instant::now();
        let words = out.len() as u64;
        let span = 2 * words * 4 + if self.queries.is_some() { 16 } else { 0 };
        let slice = self.staging.slice(0..span);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        e.device.poll(wgpu::PollType::Wait { submission_index: Some(done), timeout: None }).map_err(backend_error)?;
        let mapped = rx.recv().ok().and_then(|r| r.ok());
        e.check().map_err(backend_error)?;
        if mapped.is_none() {
            return Err(backend_error("reading results back failed"));
        }
        let mut unsure = vec![0u32; out.len()];
        let mut kernel_s = 0.0;
        {
            let data = slice.get_mapped_range().map_err(backend_error)?;
            let all: &[u32] = bytemuck::cast_slice(&data);
            out.copy_from_slice(&all[..out.len()]);
            unsure.copy_from_slice(&all[out.len()..2 * out.len()]);
            if self.queries.is_some() {
                let ts: &[u64] = bytemuck::cast_slice(&data[(2 * words * 4) as usize..]);
                kernel_s = ts[1].saturating_sub(ts[0]) as f64 * e.queue.get_timestamp_period() as f64 * 1e-9;
            }
        }
        self.staging.unmap();
        Ok(Readback { unsure, kernel_s, readback_s: t0.elapsed().as_secs_f64() })
    }
}

/// Fill `out` (words from `first_word`) in sub-tiles of at most `sub` words on two slots, so
/// that sub-tile i + 1 computes while sub-tile i is read back and resolved: `submit(slot,
/// first_bit, words)` records one, `collect(slot, index, first_bit, out)` finishes it.
pub(super) fn pipelined(
    slots: &[Slot],
    out: &mut [u32],
    sub: usize,
    first_word: u64,
    submit: impl Fn(&Slot, u64, u64) -> wgpu::SubmissionIndex,
    mut collect: impl FnMut(&Slot, wgpu::SubmissionIndex, u64, &mut [u32]) -> Result<()>,
) -> Result<()> {
    let chunks: Vec<(usize, usize)> = (0..out.len()).step_by(sub).map(|s| (s, (s + sub).min(out.len()))).collect();
    let bit_of = |s: usize| (first_word + s as u64) * 32;
    let mut pending: Option<(usize, wgpu::SubmissionIndex)> = None;
    for (i, &(s, e)) in chunks.iter().enumerate() {
        let done = submit(&slots[i % 2], bit_of(s), (e - s) as u64);
        if let Some((prev, idx)) = pending.replace((i, done)) {
            let (ps, pe) = chunks[prev];
            collect(&slots[prev % 2], idx, bit_of(ps), &mut out[ps..pe])?;
        }
    }
    if let Some((last, idx)) = pending {
        let (s, e) = chunks[last];
        collect(&slots[last % 2], idx, bit_of(s), &mut out[s..e])?;
    }
    Ok(())
}

#[cfg(test)]
pub(super) mod tests {
    use super::Tile;
    use std::mem::offset_of;
    use wgpu::naga;

    /// The fields of the struct `name` in shader `source`, with offsets, and its size.
    fn shader_struct(source: &str, name: &str) -> (Vec<(String, usize)>, usize) {
        let module = naga::front::wgsl::parse_str(source).expect("shader parses");
        let (members, span) = module
            .types
            .iter()
            .find_map(|(_, t)| match &t.inner {
                naga::TypeInner::Struct { members, span } if t.name.as_deref() == Some(name) => {
                    Some((members.clone(), *span))
                }
                _ => None,
            })
            .unwrap_or_else(|| panic!("struct {name} in the shader"));
        (members.iter().map(|m| (m.name.clone().unwrap_or_default(), m.offset as usize)).collect(), span as usize)
    }

    /// The Rust `Tile` and shared/colex.wgsl's `struct Tile` agree field by field, as both
    /// kernels build it.
    #[test]
    fn tile_layout_matches_the_shaders() {
        let rust = [
            ("n", offset_of!(Tile, n)),
            ("k", offset_of!(Tile, k)),
            ("words", offset_of!(Tile, words)),
            ("load", offset_of!(Tile, load)),
            ("start", offset_of!(Tile, start)),
            ("rho0", offset_of!(Tile, rho0)),
            ("stride", offset_of!(Tile, stride)),
            ("bits_left", offset_of!(Tile, bits_left)),
            ("exact", offset_of!(Tile, exact)),
            ("dispatch_x", offset_of!(Tile, dispatch_x)),
        ];
        for source in [super::super::shader_source(), super::super::solid_shader_source()] {
            assert_layout(&source, "Tile", &rust, std::mem::size_of::<Tile>());
        }
    }

    /// WGSL struct `name` of `source` has the fields and offsets `rust` and spans `size` bytes.
    pub(crate) fn assert_layout(source: &str, name: &str, rust: &[(&str, usize)], size: usize) {
        let (shader, span) = shader_struct(source, name);
        let rust: Vec<(String, usize)> = rust.iter().map(|(n, o)| (n.to_string(), *o)).collect();
        assert_eq!(shader, rust, "struct {name}");
        assert_eq!(span, size, "struct {name}");
    }
}
