//! The roadmap: buffer + union of the obstacles, exact segment Voronoi, filtering.

pub mod graph;

pub use graph::{Edge, EdgeId, Node, NodeId, Roadmap};
