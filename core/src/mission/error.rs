//! Errors of blob encoding, decoding and validation.

use core::fmt;

/// Which part of the blob a problem was found in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum Section {
    /// Vehicle id and fleet size.
    Identity,
    /// Geographic origin.
    Origin,
    /// Vehicle profile.
    Profile,
    /// Error budget.
    Budget,
    /// The timed route.
    Route,
    /// Launch direction.
    Launch,
    /// Altitude layers.
    Layers,
    /// Roadmap nodes.
    Nodes,
    /// Roadmap edges.
    Edges,
    /// Roadmap base node.
    Base,
    /// Neighbour schedule headers.
    Neighbours,
    /// Neighbour schedule points.
    NeighbourPoints,
    /// Failsafe settings.
    Failsafe,
    /// Contingency schedules.
    Contingencies,
}

/// What is wrong with a value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum Problem {
    /// NaN or infinite.
    NotFinite,
    /// Negative where only `≥ 0` makes sense.
    Negative,
    /// Zero or negative where only `> 0` makes sense.
    NotPositive,
    /// Not strictly increasing (times, layer altitudes).
    NotIncreasing,
    /// Outside its permitted range (e.g. altitude outside the band, latitude over 90°).
    OutOfRange,
    /// A minimum above its maximum (e.g. `vmin > vmax`).
    MinAboveMax,
    /// An index that points past its table or at itself.
    BadIndex,
    /// A list that must not be empty (or too short) is.
    TooShort,
    /// A leg that needs more than `vmax` to be flown on time.
    TooFast,
    /// Two entries that must be distinct are not.
    Duplicate,
}

/// A value that failed validation, and where it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ValidationError {
    /// Section of the blob.
    pub section: Section,
    /// Entry index within the section (0 for single-valued sections).
    pub index: u32,
    /// Field name.
    pub field: &'static str,
    /// What is wrong.
    pub problem: Problem,
}

/// Why a blob could not be decoded. One variant per failure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum DecodeError {
    /// The bytes end before the header or before the length the header declares.
    Truncated {
        /// Bytes needed.
        needed: u32,
        /// Bytes available.
        got: u32,
    },
    /// The first four bytes are not the sortie magic.
    BadMagic,
    /// A format version this core does not know.
    UnsupportedVersion(u16),
    /// Header flag bits this core does not know.
    UnknownFlags(u16),
    /// The declared payload is larger than [`crate::config::MAX_BLOB_BYTES`].
    TooLarge(u32),
    /// The CRC-32 over header and payload does not match.
    BadCrc {
        /// CRC stored in the header.
        stored: u32,
        /// CRC computed over the bytes.
        computed: u32,
    },
    /// A section's bytes are not a valid encoding.
    Malformed(Section),
    /// A list holds more entries than the core's capacity.
    OverCapacity {
        /// Section of the list.
        section: Section,
        /// Declared count.
        count: u32,
        /// Capacity ([`crate::config`]).
        capacity: u32,
    },
    /// The payload has bytes after its last section.
    TrailingBytes(u32),
    /// A value is out of range.
    Invalid(ValidationError),
    /// A contingency was read from a blob other than the one validated before takeoff.
    ForeignBlob {
        /// CRC of the blob validated before takeoff.
        validated: u32,
        /// CRC of the blob given now.
        got: u32,
    },
}

/// Why a mission could not be encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum EncodeError {
    /// The output buffer is too small; at least this many bytes are needed so far.
    BufferFull(u32),
    /// More contingencies than [`crate::config::MAX_CONTINGENCIES`].
    TooManyContingencies(u32),
    /// The encoded blob would exceed [`crate::config::MAX_BLOB_BYTES`].
    TooLarge(u32),
    /// The mission (or a contingency) fails validation; a decoder would reject it.
    Invalid(ValidationError),
}

impl From<ValidationError> for DecodeError {
    fn from(e: ValidationError) -> Self {
        Self::Invalid(e)
    }
}

impl From<ValidationError> for EncodeError {
    fn from(e: ValidationError) -> Self {
        Self::Invalid(e)
    }
}

impl fmt::Display for Section {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            Self::NotFinite => "is NaN or infinite",
            Self::Negative => "is negative",
            Self::NotPositive => "is not positive",
            Self::NotIncreasing => "is not strictly increasing",
            Self::OutOfRange => "is out of range",
            Self::MinAboveMax => "has its minimum above its maximum",
            Self::BadIndex => "points to a missing or invalid entry",
            Self::TooShort => "has too few entries",
            Self::TooFast => "needs more than vmax to be flown on time",
            Self::Duplicate => "duplicates another entry",
        };
        f.write_str(s)
    }
}

impl fmt::Display for ValidationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} [{}] field `{}` {}",
            self.section, self.index, self.field, self.problem
        )
    }
}

impl fmt::Display for DecodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Truncated { needed, got } => {
                write!(f, "blob truncated: {needed} bytes needed, {got} present")
            }
            Self::BadMagic => f.write_str("not a sortie mission blob (bad magic)"),
            Self::UnsupportedVersion(v) => write!(f, "unsupported blob format version {v}"),
            Self::UnknownFlags(x) => write!(f, "unknown header flags {x:#06x}"),
            Self::TooLarge(n) => write!(f, "declared payload of {n} bytes exceeds the maximum"),
            Self::BadCrc { stored, computed } => {
                write!(
                    f,
                    "CRC mismatch: stored {stored:#010x}, computed {computed:#010x}"
                )
            }
            Self::Malformed(s) => write!(f, "malformed section {s}"),
            Self::OverCapacity {
                section,
                count,
                capacity,
            } => write!(
                f,
                "section {section}: {count} entries exceed capacity {capacity}"
            ),
            Self::TrailingBytes(n) => write!(f, "{n} unexpected bytes after the last section"),
            Self::Invalid(e) => write!(f, "invalid value: {e}"),
            Self::ForeignBlob { validated, got } => write!(
                f,
                "blob {got:#010x} is not the blob {validated:#010x} validated before takeoff"
            ),
        }
    }
}

impl fmt::Display for EncodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BufferFull(n) => write!(f, "output buffer too small (needs more than {n} bytes)"),
            Self::TooManyContingencies(n) => write!(f, "{n} contingencies exceed the capacity"),
            Self::TooLarge(n) => write!(f, "blob of {n} bytes exceeds the maximum"),
            Self::Invalid(e) => write!(f, "invalid mission: {e}"),
        }
    }
}

impl core::error::Error for DecodeError {}
impl core::error::Error for EncodeError {}
impl core::error::Error for ValidationError {}
