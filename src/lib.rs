//! # gaitmap
//!
//! Precomputed grasp maps for planning finger gaits in in-hand (micro)manipulation with
//! friction and adhesion, after Seon, Dahmouche and Gauthier (ICRA 2016, MARSS 2016):
//! the equilibrium maps M_k (which k-finger grasps hold the object) and the re-grasping maps
//! D_k (from which grasps a finger can be lifted off).
//!
//! Data flows one way: [`model`] (contacts, the input domain, wrench records, single-tuple
//! decisions) → [`index`] (ranks, the D-bit layout, tiles) → [`backend`] (fill tiles) →
//! [`generate`] (the one tile driver) → [`store`] (map files, safe outputs, numpy export) →
//! [`plan`] (the A* planner over map files or maps computed on demand) and [`render`].
//!
//! ```
//! use gaitmap::model::{shape::Shape, Params, Problem, decide};
//! let contacts = Shape::parse("circle:50").unwrap().sample(36, 7.0).unwrap();
//! let params = Params { mu: 0.3, pull_off: 0.0, adhesion_model: Default::default(), wext: [0.0; 3], radius: 7.0 };
//! let problem = Problem::new(&contacts, params);
//! // Antipodal contacts (0 and 18 of 36) hold a circle; neighbours at 90° do not.
//! assert!(decide::equilibrium(&problem, &[0, 18]));
//! assert!(!decide::equilibrium(&problem, &[0, 9]));
//! ```

pub mod backend;
mod error;
pub mod generate;
pub mod index;
pub mod model;
pub mod plan;
pub mod render;
pub mod shard;
pub mod store;

pub use error::{Error, Result};
