//! Time-optimal speed profiles, vehicle profiles, energy and wind.
