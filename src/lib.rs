//! gasnav: active gas-source search by a mobile robot with a 3D LiDAR.
//!
//! This umbrella crate re-exports the workspace's library crates under short
//! module names and owns the examples (`cargo run --release --example NAME`)
//! and the cross-crate tests. Depend on a single crate (e.g. `gasnav-sac`)
//! when you need only that part.

pub use gasnav_encode as encode;
pub use gasnav_expert as expert;
pub use gasnav_plume as plume;
pub use gasnav_record as record;
pub use gasnav_reward as reward;
pub use gasnav_sac as sac;
pub use gasnav_sim as sim;
pub use gasnav_task as task;
