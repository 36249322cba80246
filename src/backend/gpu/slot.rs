//! One sub-tile in flight: its buffers, the recorded dispatch, and the readback that waits
//! for that submission only; and the schedule that keeps two of them busy. Shared by the
//! planar and the solid kernels, which differ only in their parameters and inputs.

use super::engine::Engine;
use crate::{Error, Result};
use std::time::Instant;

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
