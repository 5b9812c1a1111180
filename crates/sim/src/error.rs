//! Errors of model loading and of world construction.

use std::path::PathBuf;

/// Why a URDF could not become a [`RobotModel`](crate::RobotModel). Every variant names the
/// link or joint at fault.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file could not be read.
    #[error("cannot read URDF file {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The text is not a URDF urdf-rs can read (malformed XML, missing attributes...).
    #[error("URDF does not parse: {0}")]
    Parse(String),
    /// One of the 12 Go2 leg joints is absent.
    #[error("URDF has no joint named `{0}` (the Go2 model needs all 12 leg joints)")]
    MissingJoint(String),
    /// A link the model needs (a foot) is absent.
    #[error("URDF has no link named `{0}`")]
    MissingLink(String),
    /// A joint refers to a link that is not defined.
    #[error("joint `{joint}` refers to link `{link}`, which the URDF does not define")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// Two links or two joints share a name.
    #[error("the URDF defines `{0}` twice")]
    Duplicate(String),
    /// The links do not form one tree.
    #[error("the URDF links do not form a tree: {0}")]
    NotATree(String),
    /// A joint is wrong (type, axis, limits, place in the leg).
    #[error("joint `{joint}`: {what}")]
    BadJoint {
        /// The joint.
        joint: String,
        /// What is wrong.
        what: String,
    },
    /// A link is wrong (mass, inertia, geometry).
    #[error("link `{link}`: {what}")]
    BadLink {
        /// The link.
        link: String,
        /// What is wrong.
        what: String,
    },
}

/// Errors of the simulator proper (configuration, terrain, batches).
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A [`SimCfg`](crate::SimCfg) value is out of range.
    #[error("invalid sim config: {0}")]
    Config(String),
    /// A terrain piece cannot become a collider.
    #[error("terrain piece {index}: {what}")]
    TerrainPiece {
        /// Index of the piece in the list given to [`TerrainShapes::new`](crate::TerrainShapes::new).
        index: usize,
        /// What is wrong.
        what: String,
    },
    /// A [`WorldBatch`](crate::WorldBatch) could not be built.
    #[error("world batch: {0}")]
    Batch(String),
}
