//! Pictures for papers and talks: map slices and overlays (the paper's Figs. 4–7), count charts
//! (Figs. 8, 11, 12), plan pictures, trails and animations (Figs. 9–16), and a solid's sampled
//! surface. Every picture is drawn once, as SVG, and rasterised from it.

mod chart;
mod figure;
mod map;
mod plan;
mod surface;

pub use chart::{line_chart, Line};
pub use figure::{Figure, Format};
pub use map::{pair_map, Layer, PairPicture};
pub use plan::PlanPictures;
pub use surface::{surface, SurfacePicture};
