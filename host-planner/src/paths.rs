//! Turn-aware all-pairs shortest paths over the roadmap.
