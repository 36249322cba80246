//! The one integration-test binary (it links once, which matters on a 2-core machine).

mod common;

mod cli;
mod cli_plan;
mod cli_util;
mod convex;
mod deploy;
mod frozen;
mod hardening;
mod mesh;
mod oracle;
mod parity;
mod pictures;
mod planner;
mod properties;
mod shaders;
mod shard;
mod solid;
mod solid_cli;
mod solid_parity;
mod store;
mod tiles;
