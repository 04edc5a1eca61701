//! OpenStreetMap readers: XML (`.osm`, quick-xml) and PBF (`.osm.pbf`, osmpbf) into one in-memory
//! form, [`OsmData`]; [`super::assemble`] turns its buildings into polygons.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// A way: node references and tags.
#[derive(Debug, Clone, Default)]
pub(crate) struct OsmWay {
    pub refs: Vec<i64>,
    pub tags: BTreeMap<String, String>,
}

/// A relation member that is a way (other member types are not needed for buildings).
#[derive(Debug, Clone)]
pub(crate) struct OsmMember {
    pub way: i64,
    pub role: String,
}

/// A relation: its way members and tags.
#[derive(Debug, Clone, Default)]
pub(crate) struct OsmRelation {
    pub id: i64,
    pub members: Vec<OsmMember>,
    pub tags: BTreeMap<String, String>,
}

/// Nodes (lon, lat degrees), ways and relations of an extract.
#[derive(Debug, Default)]
pub(crate) struct OsmData {
    pub nodes: HashMap<i64, [f64; 2]>,
    pub ways: BTreeMap<i64, OsmWay>,
    pub relations: Vec<OsmRelation>,
}

/// Why an OpenStreetMap extract could not be read.
#[derive(Debug, thiserror::Error)]
pub enum OsmError {
    /// An attribute is malformed.
    #[error("bad XML attribute")]
    Attribute(#[source] quick_xml::events::attributes::AttrError),
    /// An attribute's value cannot be unescaped. (quick-xml's error shows its own cause, so it is
    /// part of the message rather than a source.)
    #[error("bad XML attribute value: {0}")]
    AttributeValue(quick_xml::Error),
    /// The XML does not parse (quick-xml's error is part of the message, as above).
    #[error("XML error at byte {at}: {error}")]
    Xml {
        /// Byte offset where the reader stopped.
        at: u64,
        /// What the XML reader found.
        error: quick_xml::Error,
    },
    /// An element lacks an attribute it needs.
    #[error("byte {at}: <{what}> lacks a required attribute")]
    MissingAttribute {
        /// Byte offset of the element.
        at: u64,
        /// The element and attribute, e.g. `node lat`.
        what: &'static str,
    },
    /// A numeric attribute does not parse.
    #[error("byte {at}: <{what}> has a malformed number \"{value}\"")]
    BadNumber {
        /// Byte offset of the element.
        at: u64,
        /// The element and attribute, e.g. `node lat`.
        what: &'static str,
        /// The value given.
        value: String,
    },
    /// The text has no `<osm>` element.
    #[error("not OSM XML: no <osm> element")]
    NotOsm,
    /// The PBF file cannot be opened.
    #[error("cannot open PBF")]
    OpenPbf(#[source] osmpbf::Error),
    /// The PBF file does not decode.
    #[error("bad PBF")]
    BadPbf(#[source] osmpbf::Error),
    /// The PBF decoder panicked on malformed data (osmpbf 0.3.8 unwraps a relation member type
    /// outside node/way/relation); the panic is caught so a bad file is an error, not a crash.
    #[error("bad PBF: the decoder failed on malformed data ({0})")]
    PbfDecoderPanic(String),
}

fn attr(e: &quick_xml::events::BytesStart<'_>, key: &str) -> Result<Option<String>, OsmError> {
    for a in e.attributes() {
        let a = a.map_err(OsmError::Attribute)?;
        if a.key.as_ref() == key {
            let v = a
                .normalized_value(quick_xml::XmlVersion::Implicit1_0)
                .map_err(OsmError::AttributeValue)?;
            return Ok(Some(v.into_owned()));
        }
    }
    Ok(None)
}

fn num<T: std::str::FromStr>(
    v: Option<String>,
    what: &'static str,
    at: u64,
) -> Result<T, OsmError> {
    let s = v.ok_or(OsmError::MissingAttribute { at, what })?;
    s.parse()
        .map_err(|_| OsmError::BadNumber { at, what, value: s })
}

/// Parses OSM XML text.
pub(crate) fn read_xml(text: &str) -> Result<OsmData, OsmError> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    let mut data = OsmData::default();
    // What the current open element is, so nested <nd>/<tag>/<member> attach to it.
    enum Open {
        None,
        Way(i64, OsmWay),
        Relation(OsmRelation),
        Other,
    }
    let mut open = Open::None;
    let mut saw_osm = false;
    loop {
        let at = reader.buffer_position();
        let ev = reader
            .read_event()
            .map_err(|error| OsmError::Xml { at, error })?;
        match ev {
            Event::Eof => break,
            Event::Start(ref e) | Event::Empty(ref e) => {
                let empty = matches!(ev, Event::Empty(_));
                match e.name().as_ref() {
                    "osm" => saw_osm = true,
                    "node" => {
                        let id: i64 = num(attr(e, "id")?, "node id", at)?;
                        let lat: f64 = num(attr(e, "lat")?, "node lat", at)?;
                        let lon: f64 = num(attr(e, "lon")?, "node lon", at)?;
                        data.nodes.insert(id, [lon, lat]);
                        if !empty {
                            open = Open::Other;
                        }
                    }
                    "way" => {
                        let id: i64 = num(attr(e, "id")?, "way id", at)?;
                        if empty {
                            data.ways.insert(id, OsmWay::default());
                        } else {
                            open = Open::Way(id, OsmWay::default());
                        }
                    }
                    "relation" => {
                        let id: i64 = num(attr(e, "id")?, "relation id", at)?;
                        let r = OsmRelation {
                            id,
                            ..OsmRelation::default()
                        };
                        if empty {
                            data.relations.push(r);
                        } else {
                            open = Open::Relation(r);
                        }
                    }
                    "nd" => {
                        if let Open::Way(_, w) = &mut open {
                            w.refs.push(num(attr(e, "ref")?, "nd ref", at)?);
                        }
                    }
                    "tag" => {
                        let k = attr(e, "k")?.unwrap_or_default();
                        let v = attr(e, "v")?.unwrap_or_default();
                        match &mut open {
                            Open::Way(_, w) => {
                                w.tags.insert(k, v);
                            }
                            Open::Relation(r) => {
                                r.tags.insert(k, v);
                            }
                            _ => {}
                        }
                    }
                    "member" => {
                        if let Open::Relation(r) = &mut open
                            && attr(e, "type")?.as_deref() == Some("way")
                        {
                            r.members.push(OsmMember {
                                way: num(attr(e, "ref")?, "member ref", at)?,
                                role: attr(e, "role")?.unwrap_or_default(),
                            });
                        }
                    }
                    _ => {}
                }
            }
            Event::End(ref e) => {
                if matches!(e.name().as_ref(), "node" | "way" | "relation") {
                    match std::mem::replace(&mut open, Open::None) {
                        Open::Way(id, w) => {
                            data.ways.insert(id, w);
                        }
                        Open::Relation(r) => data.relations.push(r),
                        Open::None | Open::Other => {}
                    }
                }
            }
            _ => {}
        }
    }
    if !saw_osm {
        return Err(OsmError::NotOsm);
    }
    Ok(data)
}

/// Reads an OSM PBF file (streamed from disk: an extract can be far larger than its buildings).
pub(crate) fn read_pbf(path: &Path) -> Result<OsmData, OsmError> {
    read_pbf_from(osmpbf::ElementReader::from_path(path).map_err(OsmError::OpenPbf)?)
}

/// Reads OSM PBF data held in memory (the fuzzing entry point, and any caller that already has
/// the bytes); decodes exactly as [`read_pbf`] does.
pub(crate) fn read_pbf_bytes(bytes: &[u8]) -> Result<OsmData, OsmError> {
    read_pbf_from(osmpbf::ElementReader::new(bytes))
}

fn read_pbf_from<R: std::io::Read + Send>(
    reader: osmpbf::ElementReader<R>,
) -> Result<OsmData, OsmError> {
    // osmpbf panics instead of failing on some malformed blocks (found by the `osm_pbf` fuzz
    // target: an unknown relation member type); its state is dropped with the data either way.
    let decoded = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| decode_pbf(reader)));
    decoded.unwrap_or_else(|panic| {
        let why = panic
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| panic.downcast_ref::<&str>().copied())
            .unwrap_or("panic");
        Err(OsmError::PbfDecoderPanic(why.to_string()))
    })
}

fn decode_pbf<R: std::io::Read + Send>(
    reader: osmpbf::ElementReader<R>,
) -> Result<OsmData, OsmError> {
    use osmpbf::{Element, RelMemberType};
    let mut data = OsmData::default();
    let tags = |it: &mut dyn Iterator<Item = (&str, &str)>| -> BTreeMap<String, String> {
        it.map(|(k, v)| (k.to_string(), v.to_string())).collect()
    };
    reader
        .for_each(|el| match el {
            Element::Node(n) => {
                data.nodes.insert(n.id(), [n.lon(), n.lat()]);
            }
            Element::DenseNode(n) => {
                data.nodes.insert(n.id(), [n.lon(), n.lat()]);
            }
            Element::Way(w) => {
                data.ways.insert(
                    w.id(),
                    OsmWay {
                        refs: w.refs().collect(),
                        tags: tags(&mut w.tags()),
                    },
                );
            }
            Element::Relation(r) => {
                let members = r
                    .members()
                    .filter(|m| m.member_type == RelMemberType::Way)
                    .map(|m| OsmMember {
                        way: m.member_id,
                        role: m.role().unwrap_or("").to_string(),
                    })
                    .collect();
                data.relations.push(OsmRelation {
                    id: r.id(),
                    members,
                    tags: tags(&mut r.tags()),
                });
            }
        })
        .map_err(OsmError::BadPbf)?;
    Ok(data)
}
