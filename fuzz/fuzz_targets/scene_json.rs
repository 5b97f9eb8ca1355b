//! Scene JSON over arbitrary text: parsed, built into the core's scene and planned with every
//! policy; errors are typed, nothing panics.
#![no_main]

use budge::{Config, Planner, Policy};
use budge_host::scene_file::SceneFile;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(file) = SceneFile::from_json(text) else {
        return;
    };
    let Ok(scene) = file.to_scene() else {
        return;
    };
    let Ok(planner) = Planner::new(Config::default()) else {
        return;
    };
    for policy in Policy::ALL {
        let _ = planner.plan(&scene, policy, 1);
    }
});
