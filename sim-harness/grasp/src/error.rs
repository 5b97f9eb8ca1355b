//! Errors of the grasp oracle.

/// Errors of the grasp oracle: bad input is refused with a sentence, never a panic.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GraspError {
    /// An object's geometry or mass is unusable.
    #[error("object {id}: {what}")]
    BadObject {
        /// The object's id.
        id: u32,
        /// What is wrong.
        what: &'static str,
    },
    /// The bin is not a finite box with positive size.
    #[error("bin: {0}")]
    BadBin(&'static str),
    /// A configuration value is out of range.
    #[error("grasp config: {0}")]
    BadConfig(&'static str),
    /// Two objects share an id.
    #[error("two objects have id {0}")]
    DuplicateId(u32),
    /// An object index past the end of the scene.
    #[error("object index {index} out of range for {len} objects")]
    NoSuchObject {
        /// The index asked for.
        index: usize,
        /// Number of objects in the scene.
        len: usize,
    },
    /// A grasp given by the caller is not finite or not unit length.
    #[error("grasp: {0}")]
    BadGrasp(&'static str),
    /// A jaw grasp whose axis and approach are not perpendicular, so they span no
    /// orthonormal gripper frame (the collision boxes would be sheared).
    #[error("grasp: axis and approach must be perpendicular within {tolerance} (|axis·approach| = {dot})")]
    NotOrthonormal {
        /// |axis · approach|.
        dot: f32,
        /// The largest accepted |axis · approach|.
        tolerance: f32,
    },
    /// A wrench set given for Ferrari–Canny ε is unusable.
    #[error("wrench set: {0}")]
    BadWrench(&'static str),
}
