//! Travel times: vehicle profiles, energy models, wind, the 1D time-optimal speed profile
//! (docs/method.md, Step 7: speed profiles) and the surveillance targets that the all-pairs search
//! connects.

pub mod energy;
pub mod profile;
pub mod speed_profile;
pub mod targets;
pub mod wind;

pub use energy::EnergyModel;
pub use profile::{Endurance, EnduranceExceeded, ProfileError, VehicleProfile};
pub use speed_profile::{Sample, SpeedProfile, SpeedProfileError};
pub use wind::{Allowances, ParseWindError, Wind, WindError};
