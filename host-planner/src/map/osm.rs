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

fn attr(e: &quick_xml::events::BytesStart<'_>, key: &str) -> Result<Option<String>, String> {
    for a in e.attributes() {
        let a = a.map_err(|err| format!("bad XML attribute: {err}"))?;
        if a.key.as_ref() == key {
            let v = a
                .normalized_value(quick_xml::XmlVersion::Implicit1_0)
                .map_err(|err| format!("bad XML attribute value: {err}"))?;
            return Ok(Some(v.into_owned()));
        }
    }
    Ok(None)
}

fn num<T: std::str::FromStr>(v: Option<String>, what: &str, at: u64) -> Result<T, String> {
    let s = v.ok_or_else(|| format!("byte {at}: <{what}> lacks a required attribute"))?;
    s.parse()
        .map_err(|_| format!("byte {at}: <{what}> has a malformed number \"{s}\""))
}

/// Parses OSM XML text.
pub(crate) fn read_xml(text: &str) -> Result<OsmData, String> {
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
            .map_err(|e| format!("XML error at byte {at}: {e}"))?;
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
        return Err("not OSM XML: no <osm> element".into());
    }
    Ok(data)
}

/// Reads an OSM PBF file.
pub(crate) fn read_pbf(path: &Path) -> Result<OsmData, String> {
    use osmpbf::{Element, ElementReader, RelMemberType};
    let reader = ElementReader::from_path(path).map_err(|e| format!("cannot open PBF: {e}"))?;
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
        .map_err(|e| format!("bad PBF: {e}"))?;
    Ok(data)
}
