//! Encoding and decoding of the blob (layout in the [module docs](super)).

use heapless::Vec;
use serde::{Serialize, de::DeserializeOwned};

use super::error::{DecodeError, EncodeError, Problem, Section, ValidationError};
use super::types::{Contingency, ContingencyIndex, Mission, VehicleProfile, Waypoint};
use super::validate;
use crate::config::{MAX_BLOB_BYTES, MAX_CONTINGENCIES, MAX_WAYPOINTS};

/// The four magic bytes at the start of every blob.
pub const MAGIC: [u8; 4] = *b"SRTM";
/// The blob format version this core writes and reads.
pub const VERSION: u16 = 1;
/// Header length in bytes.
pub const HEADER_LEN: usize = 16;
/// Flag bits this version knows (none).
const KNOWN_FLAGS: u16 = 0;

const CRC: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

fn to_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

struct Writer<'a> {
    buf: &'a mut [u8],
    pos: usize,
}

impl Writer<'_> {
    fn put<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), EncodeError> {
        let full = EncodeError::BufferFull(to_u32(self.pos));
        let rest = self.buf.get_mut(self.pos..).ok_or(full)?;
        let used = postcard::to_slice(v, rest).map_err(|_| full)?.len();
        self.pos += used;
        Ok(())
    }

    fn put_seq<T: Serialize>(&mut self, items: &[T]) -> Result<(), EncodeError> {
        self.put(&to_u32(items.len()))?;
        for it in items {
            self.put(it)?;
        }
        Ok(())
    }
}

struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn take<T: DeserializeOwned>(&mut self, s: Section) -> Result<T, DecodeError> {
        let rest = self.buf.get(self.pos..).ok_or(DecodeError::Malformed(s))?;
        let (v, tail) = postcard::take_from_bytes(rest).map_err(|_| DecodeError::Malformed(s))?;
        self.pos += rest.len() - tail.len();
        Ok(v)
    }

    fn count(&mut self, s: Section, capacity: usize) -> Result<usize, DecodeError> {
        let n: u32 = self.take(s)?;
        let n_us = usize::try_from(n).unwrap_or(usize::MAX);
        if n_us > capacity {
            return Err(DecodeError::OverCapacity {
                section: s,
                count: n,
                capacity: to_u32(capacity),
            });
        }
        Ok(n_us)
    }

    fn seq<T: DeserializeOwned, const N: usize>(
        &mut self,
        s: Section,
        out: &mut Vec<T, N>,
    ) -> Result<(), DecodeError> {
        let n = self.count(s, N)?;
        out.clear();
        for _ in 0..n {
            let v: T = self.take(s)?;
            out.push(v).map_err(|_| DecodeError::Malformed(s))?;
        }
        Ok(())
    }

    fn remaining(&self) -> usize {
        self.buf.len().saturating_sub(self.pos)
    }
}

/// Encodes a mission with no contingency schedules into `out`; returns the blob length.
pub fn encode(m: &Mission, out: &mut [u8]) -> Result<usize, EncodeError> {
    encode_with_contingencies(m, &[], out)
}

/// Encodes a mission and its contingency schedules into `out`; returns the blob length.
/// Validates everything first, so a blob that encodes is a blob that decodes.
pub fn encode_with_contingencies(
    m: &Mission,
    contingencies: &[Contingency],
    out: &mut [u8],
) -> Result<usize, EncodeError> {
    validate::mission(m)?;
    if contingencies.len() > MAX_CONTINGENCIES {
        return Err(EncodeError::TooManyContingencies(to_u32(
            contingencies.len(),
        )));
    }
    let mut check = Mission {
        contingencies: Default::default(),
        ..Mission::default()
    };
    check.vehicle_id = m.vehicle_id;
    check.fleet_size = m.fleet_size;
    for (i, c) in contingencies.iter().enumerate() {
        validate::contingency_lost(i, c.lost, &check)?;
        check.contingencies.covered |= 1u16 << c.lost;
        contingency_route(i, &c.route, m)?;
    }

    let mut w = Writer {
        buf: out,
        pos: HEADER_LEN,
    };
    if w.buf.len() < HEADER_LEN {
        return Err(EncodeError::BufferFull(0));
    }
    w.put(&(m.vehicle_id, m.fleet_size))?;
    w.put(&m.origin)?;
    w.put(&m.profile)?;
    w.put(&m.budget)?;
    w.put_seq(&m.route)?;
    w.put(&m.launch)?;
    w.put_seq(&m.layers.layers)?;
    w.put(&(m.layers.nominal, m.layers.fallback))?;
    w.put_seq(&m.roadmap.nodes)?;
    w.put_seq(&m.roadmap.edges)?;
    w.put(&m.roadmap.base)?;
    w.put_seq(&m.neighbours)?;
    w.put_seq(&m.neighbour_points)?;
    w.put(&m.failsafe)?;
    w.put(&to_u32(contingencies.len()))?;
    for c in contingencies {
        w.put(&c.lost)?;
        w.put_seq(&c.route)?;
    }
    let total = w.pos;
    if total > MAX_BLOB_BYTES {
        return Err(EncodeError::TooLarge(to_u32(total)));
    }
    let payload_len = to_u32(total - HEADER_LEN);
    let Some((head, payload)) = w.buf.split_at_mut_checked(HEADER_LEN) else {
        return Err(EncodeError::BufferFull(0));
    };
    let payload = payload.get(..total - HEADER_LEN).unwrap_or(&[]);
    let mut h = [0u8; HEADER_LEN];
    h[0..4].copy_from_slice(&MAGIC);
    h[4..6].copy_from_slice(&VERSION.to_le_bytes());
    h[6..8].copy_from_slice(&0u16.to_le_bytes());
    h[8..12].copy_from_slice(&payload_len.to_le_bytes());
    let mut digest = CRC.digest();
    digest.update(&h[0..12]);
    digest.update(payload);
    h[12..16].copy_from_slice(&digest.finalize().to_le_bytes());
    head.copy_from_slice(&h);
    Ok(total)
}

fn contingency_route(i: usize, r: &[Waypoint], m: &Mission) -> Result<(), ValidationError> {
    validate::route(Section::Contingencies, r, &m.profile).map_err(|mut e| {
        e.index = contingency_index(i, e.index as usize);
        e
    })
}

/// Index reported for waypoint `j` of contingency `i`: `i · 65536 + j`.
fn contingency_index(i: usize, j: usize) -> u32 {
    to_u32(i.saturating_mul(65536).saturating_add(j))
}

/// The CRC stored in the header of a blob whose header [`payload`] accepted.
fn stored_crc(blob: &[u8]) -> u32 {
    match blob.get(12..HEADER_LEN) {
        Some(&[a, b, c, d]) => u32::from_le_bytes([a, b, c, d]),
        _ => 0,
    }
}

/// Checks the header and CRC; returns the payload.
fn payload(blob: &[u8]) -> Result<&[u8], DecodeError> {
    let got = to_u32(blob.len());
    let h: &[u8; HEADER_LEN] = blob
        .get(..HEADER_LEN)
        .and_then(|h| h.try_into().ok())
        .ok_or(DecodeError::Truncated {
            needed: to_u32(HEADER_LEN),
            got,
        })?;
    if h[0..4] != MAGIC {
        return Err(DecodeError::BadMagic);
    }
    let version = u16::from_le_bytes([h[4], h[5]]);
    if version != VERSION {
        return Err(DecodeError::UnsupportedVersion(version));
    }
    let flags = u16::from_le_bytes([h[6], h[7]]);
    if flags & !KNOWN_FLAGS != 0 {
        return Err(DecodeError::UnknownFlags(flags));
    }
    let len = u32::from_le_bytes([h[8], h[9], h[10], h[11]]);
    let len_us = usize::try_from(len).unwrap_or(usize::MAX);
    if len_us > MAX_BLOB_BYTES - HEADER_LEN {
        return Err(DecodeError::TooLarge(len));
    }
    let end = HEADER_LEN + len_us;
    let payload = blob.get(HEADER_LEN..end).ok_or(DecodeError::Truncated {
        needed: to_u32(end),
        got,
    })?;
    let stored = u32::from_le_bytes([h[12], h[13], h[14], h[15]]);
    let mut digest = CRC.digest();
    digest.update(&h[0..12]);
    digest.update(payload);
    let computed = digest.finalize();
    if computed != stored {
        return Err(DecodeError::BadCrc { stored, computed });
    }
    Ok(payload)
}

/// Decodes and validates a blob.
///
/// Returns the mission by value; on a small MCU prefer [`decode_into`] with a `static` mission.
pub fn decode(blob: &[u8]) -> Result<Mission, DecodeError> {
    let mut m = Mission::default();
    decode_into(blob, &mut m)?;
    Ok(m)
}

/// Decodes and validates a blob into `m` (overwriting it). On error `m` holds partial data and
/// must not be flown.
pub fn decode_into(blob: &[u8], m: &mut Mission) -> Result<(), DecodeError> {
    let payload = payload(blob)?;
    let mut r = Reader {
        buf: payload,
        pos: 0,
    };
    (m.vehicle_id, m.fleet_size) = r.take(Section::Identity)?;
    m.origin = r.take(Section::Origin)?;
    m.profile = r.take(Section::Profile)?;
    m.budget = r.take(Section::Budget)?;
    r.seq(Section::Route, &mut m.route)?;
    m.launch = r.take(Section::Launch)?;
    r.seq(Section::Layers, &mut m.layers.layers)?;
    (m.layers.nominal, m.layers.fallback) = r.take(Section::Layers)?;
    r.seq(Section::Nodes, &mut m.roadmap.nodes)?;
    r.seq(Section::Edges, &mut m.roadmap.edges)?;
    m.roadmap.base = r.take(Section::Base)?;
    r.seq(Section::Neighbours, &mut m.neighbours)?;
    r.seq(Section::NeighbourPoints, &mut m.neighbour_points)?;
    m.failsafe = r.take(Section::Failsafe)?;
    validate::mission(m)?;

    // Contingencies: validated while streaming, never stored.
    let s = Section::Contingencies;
    m.contingencies = Default::default();
    let offset = to_u32(HEADER_LEN + r.pos);
    let count = r.count(s, MAX_CONTINGENCIES)?;
    for i in 0..count {
        let lost: u8 = r.take(s)?;
        validate::contingency_lost(i, lost, m)?;
        m.contingencies.covered |= 1u16 << lost;
        let n = r.count(s, MAX_WAYPOINTS)?;
        if n < 2 {
            return Err(DecodeError::Invalid(ValidationError {
                section: s,
                index: contingency_index(i, n),
                field: "len",
                problem: Problem::TooShort,
            }));
        }
        let mut prev: Option<Waypoint> = None;
        for j in 0..n {
            let w: Waypoint = r.take(s)?;
            validate::waypoint(s, j, &w, prev.as_ref(), &m.profile).map_err(|mut e| {
                e.index = contingency_index(i, j);
                e
            })?;
            prev = Some(w);
        }
    }
    m.contingencies.count = u8::try_from(count).unwrap_or(u8::MAX);
    m.contingencies.offset = offset;
    m.contingencies.crc = stored_crc(blob);
    if r.remaining() != 0 {
        return Err(DecodeError::TrailingBytes(to_u32(r.remaining())));
    }
    Ok(())
}

/// Reads the contingency schedule for the loss of vehicle `lost` from the blob bytes into `out`.
///
/// `m` must come from decoding this same `blob` (whose CRC was then checked). Returns `Ok(false)`
/// if the blob holds no schedule for that vehicle.
pub fn contingency(
    blob: &[u8],
    m: &Mission,
    lost: u8,
    out: &mut Vec<Waypoint, MAX_WAYPOINTS>,
) -> Result<bool, DecodeError> {
    contingency_at(blob, &m.contingencies, lost, &m.profile, out)
}

/// As [`contingency`], given only the mission's contingency index (so `out` may be the
/// mission's own route buffer).
pub fn contingency_at(
    blob: &[u8],
    index: &ContingencyIndex,
    lost: u8,
    profile: &VehicleProfile,
    out: &mut Vec<Waypoint, MAX_WAYPOINTS>,
) -> Result<bool, DecodeError> {
    let s = Section::Contingencies;
    if lost >= 16 || index.covered & (1u16 << lost) == 0 {
        return Ok(false);
    }
    // The blob must be the one validated before takeoff, still intact.
    payload(blob)?;
    let got = stored_crc(blob);
    if got != index.crc {
        return Err(DecodeError::ForeignBlob {
            validated: index.crc,
            got,
        });
    }
    let start = usize::try_from(index.offset).unwrap_or(usize::MAX);
    let buf = blob.get(start..).ok_or(DecodeError::Malformed(s))?;
    // Validate the whole schedule first, then copy it: a schedule that fails its checks leaves
    // `out` (the route being flown) untouched.
    if !stream_contingency(buf, lost, profile, |_| Ok(()))? {
        return Ok(false);
    }
    out.clear();
    stream_contingency(buf, lost, profile, |w| {
        out.push(w).map_err(|_| DecodeError::Malformed(s))
    })
}

/// Finds the schedule for `lost` in the contingency section `buf`, checks every waypoint with the
/// pre-flight checks and hands each to `sink`. Returns whether the schedule exists.
fn stream_contingency(
    buf: &[u8],
    lost: u8,
    profile: &VehicleProfile,
    mut sink: impl FnMut(Waypoint) -> Result<(), DecodeError>,
) -> Result<bool, DecodeError> {
    let s = Section::Contingencies;
    let mut r = Reader { buf, pos: 0 };
    let count = r.count(s, MAX_CONTINGENCIES)?;
    for i in 0..count {
        let who: u8 = r.take(s)?;
        let n = r.count(s, MAX_WAYPOINTS)?;
        if who == lost {
            if n < 2 {
                return Err(DecodeError::Invalid(ValidationError {
                    section: s,
                    index: contingency_index(i, n),
                    field: "len",
                    problem: Problem::TooShort,
                }));
            }
            let mut prev: Option<Waypoint> = None;
            for j in 0..n {
                let w: Waypoint = r.take(s)?;
                validate::waypoint(s, j, &w, prev.as_ref(), profile).map_err(|mut e| {
                    e.index = contingency_index(i, j);
                    e
                })?;
                sink(w)?;
                prev = Some(w);
            }
            return Ok(true);
        }
        for _ in 0..n {
            let _: Waypoint = r.take(s)?;
        }
    }
    Ok(false)
}
