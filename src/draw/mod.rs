//! Pictures of the system: the geometry with its disks ([`scene`]), run snapshots and their
//! animation ([`snapshots`]), and the embedded font every picture uses ([`font`]).

pub mod font;
pub mod scene;
pub mod snapshots;
