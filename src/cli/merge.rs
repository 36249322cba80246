//! `gaitmap merge`.

use super::INTERRUPTED;
use gaitmap::Result;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

#[derive(clap::Args)]
pub(crate) struct Args {
    /// The part files, in any order (one per shard).
    #[arg(required = true, value_name = "PARTS")]
    parts: Vec<PathBuf>,
    /// Output map file: byte-identical to what an unsharded `generate` writes.
    #[arg(short, long)]
    output: PathBuf,
}

pub(crate) fn run(a: Args) -> Result<()> {
    let inputs: Vec<&std::path::Path> = a.parts.iter().map(PathBuf::as_path).collect();
    let output = super::output(&a.output, &inputs)?;
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} merging [{bar:40}] {percent}% {binary_bytes}/{binary_total_bytes}, eta {eta}",
        )
        .expect("valid template"),
    );
    let start = std::time::Instant::now();
    let progress = |done: u64, total: u64| {
        bar.set_length(total * 4);
        bar.set_position(done * 4);
    };
    let counts = super::with_cleanup(|| gaitmap::store::merge(&a.parts, &output, &progress, &INTERRUPTED));
    bar.finish_and_clear();
    let summary: Vec<String> = counts?.iter().map(|(id, m)| format!("|{id}| = {m}")).collect();
    note!(
        "{}: {} parts merged: {} ({:.2} s)",
        a.output.display(),
        a.parts.len(),
        summary.join(", "),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
