//! Constants shared by the Rust backends and the WGSL kernels. They are written here once;
//! the shader gets them from [`wgsl_prelude`], prepended to its source, so the two can never
//! drift apart.

use crate::index::MAX_K;

/// Certificates need every value at least this far from zero (2⁻¹⁷ ≈ 7.6e-6).
///
/// Inputs are unit vectors rounded from f64 (error ≤ 2⁻²⁴ per component); a determinant of
/// three of them, computed in f32 as a cross product (exact f64 cross rounded to f32, or f32
/// products) and a dot product, is off from the exact determinant of the f64 vectors by at most
/// about 1.3e-6 (3·√3·2⁻²⁴ from the inputs plus ≤ 12 roundings of terms ≤ 1); a value with
/// the CPU's f32 b̂ (within 3.5·2⁻²⁴ per component) as its third vector, below 1.5e-6. The band
/// keeps a factor of five on top (docs/BACKENDS.md); `tests/parity.rs` compares every word on adversarial inputs and shows
/// that a band of zero breaks them.
pub(crate) const BAND: f32 = 1.0 / 131072.0;

/// Pairs at least this close to opposite are not trusted as hull separators: the segment
/// between them would pass within 0.7% of the origin and the margin would not bound the
/// distance well above the reference's tolerance.
pub(crate) const OPPOSITE: f32 = -0.9999;

/// The GPU's b = 0 test: without f64 it cannot repeat the reference's, so every tuple with
/// |b| at or below this fraction of its scale is left to the reference.
pub(crate) const GPU_ZERO_TARGET: f32 = 1.0e-4;
/// Unit roundoff of f32 (2⁻²⁴), for the GPU's error bound on b̂.
pub(crate) const F32_UNIT: f32 = 5.96e-8;

/// Most generators of one test: two friction-cone edges per finger.
pub(crate) const MAX_GENS: usize = 2 * MAX_K;
/// Pairs of generators: C(MAX_GENS, 2).
pub(crate) const MAX_PAIRS: usize = MAX_GENS * (MAX_GENS - 1) / 2;
/// Room for every certificate value: C(MAX_GENS, 3) triple determinants + the pair values.
pub(crate) const MAX_VALUES: usize = MAX_GENS * (MAX_GENS - 1) * (MAX_GENS - 2) / 6 + MAX_PAIRS;
/// u32 words per certificate entry in the shader's tables (a header and up to 8 indices).
pub(crate) const CERT_WORDS: usize = 9;
/// Gilbert steps of the solids' search for a separating direction before it gives up
/// ([`super::separate`]). Separable tuples of the bundled solids separate in a handful; members
/// never do, so this bounds what a member costs.
pub(crate) const SEARCH_ITERATIONS: u32 = 24;

/// What the solids' search asks of its direction: every point at least this far (2⁻¹⁷) on the
/// far side. On the CPU this keeps f32 rounding (below 10⁻⁶ for unit vectors in R⁶) from
/// passing a direction that then fails the f64 check; on the GPU it is the band itself
/// (docs/BACKENDS.md, "Solids").
pub(crate) const SEARCH_MARGIN: f32 = 1.0 / 131072.0;

/// The kernels' `Tile::load`: b = 0 exactly (no adhesion, no external wrench).
pub(crate) const UNLOADED: u32 = 0;
/// `Tile::load`: adhesion and no external wrench (M_k held by the witness, SPEC §1 and §5).
pub(crate) const WITNESSED: u32 = 1;
/// `Tile::load`: a target b to decide tuple by tuple.
pub(crate) const TARGETED: u32 = 2;

/// Threads per workgroup of the map kernels.
pub(crate) const WORKGROUP: u32 = 64;

/// The constants as WGSL declarations.
pub(crate) fn wgsl_prelude() -> String {
    format!(
        "// Generated from src/backend/shared.rs.\n\
         const MAX_K: u32 = {MAX_K}u;\n\
         const MAX_GENS: u32 = {MAX_GENS}u;\n\
         const MAX_PAIRS: u32 = {MAX_PAIRS}u;\n\
         const MAX_VALUES: u32 = {MAX_VALUES}u;\n\
         const CERT_WORDS: u32 = {CERT_WORDS}u;\n\
         const OPPOSITE: f32 = {OPPOSITE:?};\n\
         const GPU_ZERO_TARGET: f32 = {GPU_ZERO_TARGET:?};\n\
         const F32_UNIT: f32 = {F32_UNIT:?};\n\
         const WORKGROUP: u32 = {WORKGROUP}u;\n\
         const SEARCH_ITERATIONS: u32 = {SEARCH_ITERATIONS}u;\n\
         const SEARCH_MARGIN: f32 = {SEARCH_MARGIN:?};\n\
         const UNLOADED: u32 = {UNLOADED}u;\n\
         const WITNESSED: u32 = {WITNESSED}u;\n\
         const TARGETED: u32 = {TARGETED}u;\n"
    )
}
