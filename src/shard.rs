//! Shards: one request's maps cut into word ranges of about equal work, so that the tasks of
//! a SLURM job array or a Kubernetes Indexed Job each compute one part (`generate --shard`)
//! and `merge` joins the parts into the file an unsharded run writes (docs/SHARDING.md).
//!
//! Every task computes the same cut on its own, so the cut is a pure function of the request
//! and the shard count: a cost model evaluated on tuples sampled at fixed ranks, never a
//! timing. Each map is split into blocks of whole words, and each block costs its bit count
//! times the mean modelled cost of [`SAMPLES_PER_BLOCK`] tuples spread evenly over it:
//!
//! - every bit costs [`PER_BIT`], to visit and write;
//! - an M_k tuple costs one test more when it is feasible;
//! - a D_k bit (R, ρ) costs [`REGRASP_TEST`] more when R ∈ M_{k−1}, ρ fits beside R and there
//!   is a load (the reference decides R on the sampled ranks), and a share of R's own test.
//!
//! Shard i of each map then ends at the block boundary nearest to i/N of the map's cost. Costs
//! per bit vary along a map (feasible tuples cluster; D bits whose R ∉ M_{k−1} are settled N
//! at a time), which is why bits alone would not balance the shards.

use crate::index::{Binomials, MapId, MapKind, MAX_K};
use crate::model::ModelRef;
use crate::{Error, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::ops::Range;

/// Which shard of how many: `I/N`, shard I (0-based) of N.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardSpec {
    /// This shard, 0..count.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

/// Most shards a request is cut into.
pub const MAX_SHARDS: usize = 1 << 16;

/// The environment variables that name a task's index, by scheduler.
pub const INDEX_VARIABLES: [&str; 2] = ["SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"];

impl ShardSpec {
    /// Whether shard `index` of `count` can exist: 1 ≤ count ≤ [`MAX_SHARDS`], index < count
    /// (the rule for `--shard`, library callers and part files alike).
    pub fn is_valid(&self) -> bool {
        (1..=MAX_SHARDS).contains(&self.count) && self.index < self.count
    }

    /// Parse `I/N` or `auto/N`; `auto` reads the task index from `env` (SLURM's
    /// `SLURM_ARRAY_TASK_ID` or Kubernetes' `JOB_COMPLETION_INDEX`), and checks a SLURM array's
    /// own size and first index against N.
    pub fn parse(text: &str, env: impl Fn(&str) -> Option<String>) -> Result<ShardSpec> {
        let bad = |msg: String| Error::param("--shard", format!("'{text}': {msg}"));
        let (index, count) = text.split_once('/').ok_or_else(|| bad("expected I/N or auto/N".into()))?;
        let count: usize = count.trim().parse().map_err(|_| bad("N must be a whole number".into()))?;
        if !(1..=MAX_SHARDS).contains(&count) {
            return Err(bad(format!("N must be 1..={MAX_SHARDS}")));
        }
        let index: usize = if index.trim() == "auto" {
            let set: Vec<(&str, String)> =
                INDEX_VARIABLES.iter().filter_map(|&v| env(v).map(|value| (v, value))).collect();
            let (var, value) = match set.as_slice() {
                [] => return Err(bad(format!("auto needs {} or {} set", INDEX_VARIABLES[0], INDEX_VARIABLES[1]))),
                [one] => one.clone(),
                [a, b, ..] if a.1 != b.1 => {
                    return Err(bad(format!("{} = {} and {} = {} disagree", a.0, a.1, b.0, b.1)));
                }
                [a, ..] => a.clone(),
            };
            if var.starts_with("SLURM") {
                check_slurm_array(count, &env).map_err(bad)?;
            }
            value.trim().parse().map_err(|_| bad(format!("{var} = '{value}' is not a whole number")))?
        } else {
            index.trim().parse().map_err(|_| bad("I must be a whole number or auto".into()))?
        };
        let spec = ShardSpec { index, count };
        if !spec.is_valid() {
            return Err(bad(format!("shard {index} of {count} does not exist (I counts from 0 to N − 1)")));
        }
        Ok(spec)
    }
}

/// A SLURM array of other than N tasks numbered from 0 would leave shards out or repeat them.
fn check_slurm_array(count: usize, env: &impl Fn(&str) -> Option<String>) -> std::result::Result<(), String> {
    let number = |v: &str| match env(v) {
        None => Ok(None),
        Some(s) => s.trim().parse::<usize>().map(Some).map_err(|_| format!("{v} = '{s}' is not a whole number")),
    };
    if let Some(min) = number("SLURM_ARRAY_TASK_MIN")?.filter(|&m| m != 0) {
        return Err(format!("the SLURM array starts at {min}; submit it as --array=0-{}", count - 1));
    }
    if let Some(tasks) = number("SLURM_ARRAY_TASK_COUNT")?.filter(|&t| t != count) {
        return Err(format!("the SLURM array has {tasks} tasks, not {count}; submit it as --array=0-{}", count - 1));
    }
    Ok(())
}

/// Modelled cost of every bit, in M_k tests, whether or not a test is asked of it: visiting
/// it, and writing it out (an eighth of a byte, synced to disk). Measured on this project's
/// 2-core machine, planar, N = 2000: 0.01 to 0.08 of an M_3 test, as the disk's speed varies.
pub const PER_BIT: f64 = 0.04;

/// Modelled cost of a D_k bit whose R holds, in M_k tests: one cone test against the pull-off
/// (R's own equilibrium is decided once for N bits, and its generators are shared), where
/// there is a load; unloaded, R ∈ M_{k−1} is all D_k asks.
/// Measured on the CPU backend, planar, N = 2000: 0.5 of an M_3 test.
pub const REGRASP_TEST: f64 = 0.5;

/// Blocks per map at most (and so the granularity of a cut).
const BLOCKS_PER_MAP: u64 = 2048;

/// Fewest words per block.
const MIN_BLOCK_WORDS: u64 = 64;

/// Tuples sampled per block.
pub const SAMPLES_PER_BLOCK: u64 = 16;

/// D_k samples that share one R.
const REMOVED_PER_REST: u64 = 4;

/// The word range of every map held by each of `count` shards, in file order, for `fingers`
/// fingers over `model`'s contacts: shard i's ranges are `plan(..)[i]`. Each map is cut on its
/// own, so every shard holds about 1/count of each map's modelled cost: the balance does not
/// rest on how the model weighs one map against another (nor on the disk's speed against the
/// tests), only on the cost of blocks within a map. The shards' ranges of a map lie in order
/// and cover it once.
pub fn plan(model: ModelRef<'_>, fingers: usize, count: usize) -> Vec<Vec<(MapId, Range<u64>)>> {
    let n = model.n();
    let maps = MapId::all_for(fingers);
    // The model asks R ∈ M_{k−1} of D_k's samples; a solid's R of three or more fingers asks M₂
    // of its pairs, decided here in parallel (and kept for the fill) rather than on first use.
    if let ModelRef::Space(p) = model {
        if maps.iter().any(|&id| id.kind == MapKind::Regrasp && p.needs_pairs(id)) {
            p.prepare_pairs(|i, j| p.equilibrium(&[i, j]));
        }
    }
    let binomials = Binomials::new(n);
    let cuts: Vec<Vec<u64>> = maps
        .iter()
        .map(|&id| {
            let words = id.word_count(n).expect("validated");
            let size = words.div_ceil(BLOCKS_PER_MAP).max(MIN_BLOCK_WORDS);
            let blocks: Vec<Range<u64>> =
                (0..words.div_ceil(size)).map(|b| b * size..((b + 1) * size).min(words)).collect();
            let costs: Vec<f64> = blocks.par_iter().map(|w| block_cost(model, &binomials, id, w)).collect();
            cut(&blocks, &costs, words, count)
        })
        .collect();
    (0..count).map(|i| maps.iter().zip(&cuts).map(|(&id, c)| (id, c[i]..c[i + 1])).collect()).collect()
}

/// Word boundaries 0 = c_0 ≤ … ≤ c_count = `words` between `blocks`, c_i at the block edge
/// nearest to i/count of the total cost.
fn cut(blocks: &[Range<u64>], costs: &[f64], words: u64, count: usize) -> Vec<u64> {
    let total: f64 = costs.iter().sum();
    let mut cuts = vec![0; count + 1];
    cuts[count] = words;
    let (mut before, mut b) = (0.0, 0);
    for (i, c) in cuts.iter_mut().enumerate().take(count).skip(1) {
        let target = total * i as f64 / count as f64;
        while b < blocks.len() && before + costs[b] / 2.0 < target {
            before += costs[b];
            b += 1;
        }
        *c = blocks.get(b).map_or(words, |r| r.start);
    }
    cuts
}

/// A block's modelled cost: its bits times the mean cost of tuples sampled evenly over it.
fn block_cost(model: ModelRef<'_>, binomials: &Binomials, id: MapId, words: &Range<u64>) -> f64 {
    let n = model.n();
    let unloaded = model.unloaded();
    let bit_count = id.bit_count(n).expect("validated");
    let bits = words.start * 32..(words.end * 32).min(bit_count);
    let span = bits.end - bits.start;
    let mut held: HashMap<u64, bool> = HashMap::new();
    let mut tuple = [0u32; MAX_K];
    let samples = SAMPLES_PER_BLOCK.min(span);
    let mut sum = 0.0;
    let even =
        |i: u64, of: u64, within: &Range<u64>| within.start + ((within.end - within.start) * (2 * i + 1)) / (2 * of);
    for s in 0..samples {
        let bit = match id.kind {
            MapKind::Equilibrium => even(s, samples, &bits),
            // A few R, several ρ each: R's own test, the dear part of sampling, is asked for
            // a quarter of the samples.
            MapKind::Regrasp => {
                let groups = samples.div_ceil(REMOVED_PER_REST);
                let rank = even(s / REMOVED_PER_REST, groups, &bits) / n as u64;
                let row = (rank * n as u64).max(bits.start)..((rank + 1) * n as u64).min(bits.end);
                even(s % REMOVED_PER_REST, REMOVED_PER_REST, &row)
            }
        };
        binomials.tuple_of(id, bit, &mut tuple[..id.k]);
        sum += match id.kind {
            MapKind::Equilibrium => {
                if model.feasible(&tuple[..id.k]) {
                    1.0
                } else {
                    0.0
                }
            }
            MapKind::Regrasp => {
                let (rest, rho) = (&tuple[..id.k - 1], tuple[id.k - 1]);
                let rank = bit / n as u64;
                let holds = *held.entry(rank).or_insert_with(|| model.equilibrium(rest));
                let fits = !rest.contains(&rho) && model.feasible(&[rest, &[rho]].concat());
                let own = if model.feasible(rest) { 1.0 / n as f64 } else { 0.0 };
                own + if holds && fits && !unloaded { REGRASP_TEST } else { 0.0 }
            }
        };
    }
    if samples == 0 {
        0.0
    } else {
        (PER_BIT + sum / samples as f64) * span as f64
    }
}
