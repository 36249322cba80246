//! One sub-tile in flight: its buffers, the recorded dispatch, and the readback that waits
//! for that submission only.

use super::engine::Engine;
use super::filler::{GpuFiller, Params};
use crate::backend::shared::WORKGROUP;
use crate::index::{MapId, MapKind};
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

impl Slot {
    pub(super) fn new(e: &Engine) -> Slot {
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

impl GpuFiller<'_> {
    /// Record and submit one sub-tile into `slot`; the index is what [`Self::collect`] waits on.
    pub(super) fn submit(&self, slot: &Slot, id: MapId, first_bit: u64, words: u64) -> wgpu::SubmissionIndex {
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
    pub(super) fn collect(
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
        let count = crate::backend::resolve_unsure(self.problem, &self.binomials, id, first_bit, &unsure, out);
        let mut s = self.stats.lock().expect("stats");
        s.readback_s += readback;
        s.kernel_s += kernel;
        s.resolve_s += t1.elapsed().as_secs_f64();
        s.unsure += count;
        s.sub_tiles += 1;
        Ok(())
    }
}
