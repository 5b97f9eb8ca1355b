//! `budge-sim render --grasps` on a known box: the best grasps are drawn where the box is.

use std::path::Path;

use budge_sim::cli::{run_render, RenderArgs};
use budge_sim::objects::{Library, ShapeSpec};
use budge_sim::picture::{grasp_marks, top_view_pixel, JAW_COLOUR, SUCTION_COLOUR};
use budge_sim::state::{BinSpec, HeapState, ObjectState};

const CENTRE: [f32; 3] = [0.25, 0.2, 0.015];
const HALF: [f32; 3] = [0.03, 0.02, 0.015];

fn box_heap() -> HeapState {
    let mut state = HeapState::new(BinSpec::default(), 4);
    state.objects.push(ObjectState::placed(
        3,
        ShapeSpec::Cuboid { half_extents: HALF },
        800.0,
        0.5,
        CENTRE,
        [0.0, 0.0, 0.0, 1.0],
    ));
    state
}

fn args(heap: &Path, out: &Path, grasps: bool) -> RenderArgs {
    RenderArgs {
        heap: budge_sim::cli::SavedHeap {
            heap: heap.to_path_buf(),
            assets: None,
        },
        push: None,
        after: None,
        out: out.to_path_buf(),
        grasps,
        grasp_seed: Some(9),
    }
}

/// Pixel positions of `colour` (each channel within 8) in the picture's rows `rows`.
fn pixels_of(png: &Path, colour: (u8, u8, u8), rows: core::ops::Range<u32>) -> Vec<(u32, u32)> {
    let pix = tiny_skia::Pixmap::load_png(png).unwrap();
    let near = |a: u8, b: u8| a.abs_diff(b) <= 8;
    let mut found = Vec::new();
    for y in rows.start..rows.end.min(pix.height()) {
        for x in 0..pix.width() {
            let p = pix.pixel(x, y).unwrap().demultiply();
            if near(p.red(), colour.0) && near(p.green(), colour.1) && near(p.blue(), colour.2) {
                found.push((x, y));
            }
        }
    }
    found
}

#[test]
fn the_best_grasps_of_a_box_are_drawn_on_the_box() {
    let state = box_heap();
    let dir = tempfile::tempdir().unwrap();
    let heap = dir.path().join("box.json");
    state.save(&heap).unwrap();

    // The marks themselves: jaw contacts on the box's surface, the cup on its top face.
    let lib = Library::bundled().unwrap();
    let marks = grasp_marks(&lib, &state, 9, &heap).unwrap();
    let jaw = marks.best_jaw.expect("a 4 cm wide box has a jaw grasp");
    let cup = marks
        .best_suction
        .expect("a flat box top has a suction grasp");
    assert_eq!((jaw.object_id, cup.object_id), (3, 3));
    assert!(jaw.quality > 0.0 && cup.quality > 0.0, "{marks:?}");
    for c in jaw.contacts {
        let d: Vec<f32> = (0..3).map(|k| (c[k] - CENTRE[k]).abs() - HALF[k]).collect();
        assert!(
            d.iter().all(|&d| d <= 1e-3),
            "contact {c:?} outside the box"
        );
        assert!(d.iter().any(|&d| d >= -1e-3), "contact {c:?} not on a face");
    }
    assert!((cup.target[2] - 2.0 * HALF[2]).abs() <= 1e-3, "{cup:?}");
    assert_eq!(marks.object_jaws.len(), 1);
    assert_eq!(marks.object_cups.len(), 1);

    let plain = dir.path().join("plain.png");
    let drawn = dir.path().join("grasps.png");
    let mut text = Vec::new();
    run_render(&args(&heap, &plain, false), &mut text).unwrap();
    run_render(&args(&heap, &drawn, true), &mut text).unwrap();
    let text = String::from_utf8(text).unwrap();
    assert!(
        text.contains("best parallel-jaw") && text.contains("on object 3"),
        "{text}"
    );

    // Only the top view: rows between the bin's outer edges there (the legend is above).
    let bin = &state.bin;
    let t = bin.wall_thickness;
    let top = top_view_pixel(bin, [bin.min[0], bin.max[1] + t, 0.0])[1];
    let bottom = top_view_pixel(bin, [bin.min[0], bin.min[1] - t, 0.0])[1];
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let rows = top as u32..bottom as u32;
    let lo = top_view_pixel(bin, [CENTRE[0] - HALF[0], CENTRE[1] - HALF[1], 0.0]);
    let hi = top_view_pixel(bin, [CENTRE[0] + HALF[0], CENTRE[1] + HALF[1], 0.0]);
    // Contact dots and the cup's stroke may reach a few pixels past the outline.
    let slack = 10.0;
    let on_box = |&(x, y): &(u32, u32)| {
        let (x, y) = (x as f32, y as f32);
        x >= lo[0] - slack && x <= hi[0] + slack && y >= hi[1] - slack && y <= lo[1] + slack
    };
    for colour in [JAW_COLOUR, SUCTION_COLOUR] {
        assert!(
            pixels_of(&plain, colour, rows.clone()).is_empty(),
            "{colour:?} without --grasps"
        );
        let found = pixels_of(&drawn, colour, rows.clone());
        assert!(found.len() >= 20, "{colour:?}: {} pixels", found.len());
        let off: Vec<_> = found.iter().filter(|p| !on_box(p)).collect();
        assert!(
            off.is_empty(),
            "{colour:?} drawn away from the box: {off:?}"
        );
    }
    // The legend's swatches sit in the label row above the top view.
    for colour in [JAW_COLOUR, SUCTION_COLOUR] {
        assert!(
            !pixels_of(&drawn, colour, 0..rows.start).is_empty(),
            "{colour:?} legend"
        );
    }
    // The cup's circle is centred on its target.
    let found = pixels_of(&drawn, SUCTION_COLOUR, rows);
    let n = found.len() as f32;
    let mean = found.iter().fold([0.0, 0.0], |m, &(x, y)| {
        [m[0] + x as f32 / n, m[1] + y as f32 / n]
    });
    let target = top_view_pixel(bin, cup.target);
    assert!(
        (mean[0] - target[0]).abs() <= 3.0 && (mean[1] - target[1]).abs() <= 3.0,
        "cup pixels centred at {mean:?}, target at {target:?}"
    );

    // Before/after pair: both states get their grasps.
    let pair = dir.path().join("pair.png");
    let mut a = args(&heap, &pair, true);
    a.after = Some(heap.clone());
    let mut text = Vec::new();
    run_render(&a, &mut text).unwrap();
    let text = String::from_utf8(text).unwrap();
    assert_eq!(text.matches("best parallel-jaw").count(), 2, "{text}");
}
