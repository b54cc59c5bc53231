//! envlight: real-time environment-lighting estimation for mixed reality.
//!
//! One LDR camera frame in, 2nd-order spherical harmonics (27 floats) out. The SH contract
//! that every part of the product follows is stated once, in [`sh`]. The module map and the
//! interfaces between modules are described in `docs/DESIGN.md`.

pub mod c_enum;
pub mod classical;
pub mod colour;
pub mod error;
pub mod estimator;
pub mod ffi;
pub mod frame;
pub mod model;
pub mod model_limits;
pub mod pose;
pub mod probe;
pub mod runtime;
pub mod sh;
pub mod temporal;

pub use error::{Error, Status};
pub use sh::ShCoefficients;
