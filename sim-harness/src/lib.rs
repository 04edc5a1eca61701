//! sortie-sim: the simulation harness that drives the real `sortie-core` code.
