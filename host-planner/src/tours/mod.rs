//! Tour solvers: memetic GA, region division (URD, KVRD), NEA, min-max mTSP.
