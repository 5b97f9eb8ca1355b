//! Cross-crate tests live in tests/; this library holds what more than one of them builds.

use budge_sim::objects::{Library, ObjectShape, ShapeSpec};
use budge_sim::state::{BinSpec, HeapState, ObjectState};
use budge_sim::SimError;

/// Upright boxes placed by hand in the default tote, at rest and awake: a state with known
/// geometry, and their shapes in the same order.
///
/// Each box is `(centre x y, half extents)`, metres, bin frame; its bottom face sits `lift`
/// metres above the floor (a small lift lets a world settle it without starting in contact).
/// Ids follow the order of `boxes`; every box has friction 0.5 and the given `density`
/// (kg/m^3). `seed` is the heap's seed, which a [`budge_sim::world::World`] built from it uses.
pub fn boxes_in_tote(
    lib: &Library,
    seed: u64,
    boxes: &[([f32; 2], [f32; 3])],
    density: f32,
    lift: f32,
) -> Result<(HeapState, Vec<ObjectShape>), SimError> {
    let mut state = HeapState::new(BinSpec::default(), seed);
    let mut shapes = Vec::with_capacity(boxes.len());
    for (id, &(xy, half)) in (0u32..).zip(boxes) {
        let spec = ShapeSpec::Cuboid { half_extents: half };
        shapes.push(lib.build(&spec)?);
        state.objects.push(ObjectState::placed(
            id,
            spec,
            density,
            0.5,
            [xy[0], xy[1], half[2] + lift],
            [0.0, 0.0, 0.0, 1.0],
        ));
    }
    Ok((state, shapes))
}
