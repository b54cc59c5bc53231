//! envlight's lab: everything that produces evidence for the shipped library but does not ship.
//!
//! * [`panorama`]: HDR equirect panoramas (`.hdr`/`.exr`), sanitised and sampled by direction.
//! * [`clipdata`]: training rows of the hidden-light model (`envlight clip-features`).
//! * [`dataset`]: mixed-reality training views with exact ground truth (`envlight dataset`).
//! * [`synth`]: procedural HDR scenes for training (`envlight synth`).
//! * [`eval`]: metrics, baselines and the evaluator (`envlight eval`).
//! * [`random`]: the one random-number generator every draw comes from, and its seeding hashes.
//! * [`progress`]: the progress bars of the long-running commands.
//!
//! The shipped library is the `envlight` crate; this crate depends on it, never the reverse.

pub mod clipdata;
pub mod dataset;
pub mod eval;
pub mod panorama;
pub mod progress;
pub mod random;
pub mod synth;
pub mod turns;
