//! Every shader parses and validates with naga, so a broken shader fails `cargo test`, not a run.

use gaitmap::backend::{shader_source, solid_shader_source};
use wgpu::naga;

#[test]
fn shaders_parse_and_validate() {
    for shader in [shader_source(), solid_shader_source()] {
        let module = naga::front::wgsl::parse_str(&shader).unwrap_or_else(|e| panic!("{}", e.emit_to_string(&shader)));
        let mut v =
            naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty());
        v.validate(&module).unwrap_or_else(|e| panic!("{}", e.emit_to_string(&shader)));
        let entries: Vec<&str> = module.entry_points.iter().map(|e| e.name.as_str()).collect();
        assert_eq!(entries, ["equilibrium", "regrasp"]);
    }
}
