//! Writes, one JSON object a line, the wrench sets and Ferrari–Canny ε of a fan of
//! parallel-jaw grasps on a cube, an upright and a lying cylinder, for checking ε against an
//! independent hull (`sim-harness/scripts/ferrari-canny-crosscheck.py`, which uses qhull
//! through scipy as Dex-Net does).

use budge_grasp::shapes::{cuboid, cylinder};
use budge_grasp::{
    jaw_wrench_set, wrench_hull_epsilon, BinBox, FerrariCannyConfig, GraspConfig, GraspScene,
    JawGrasp,
};

fn main() -> Result<(), Box<dyn core::error::Error>> {
    let bin = BinBox {
        min: [0.0, 0.0],
        max: [0.6, 0.3],
        wall_height: 0.12,
    };
    let objects = [
        cuboid(1, [0.1, 0.15, 0.02], [0.02, 0.015, 0.02], 0.3, 1000.0),
        cylinder(
            2,
            [0.3, 0.15, 0.03],
            0.018,
            0.03,
            [0.0, 0.0, 1.0],
            32,
            1000.0,
        ),
        cylinder(
            3,
            [0.5, 0.15, 0.018],
            0.018,
            0.08,
            [1.0, 0.0, 0.0],
            32,
            1000.0,
        ),
    ];
    let centres = [[0.1, 0.15, 0.02], [0.3, 0.15, 0.03], [0.5, 0.15, 0.018]];
    let scene = GraspScene::new(&objects, bin)?;
    let fc = FerrariCannyConfig::default();
    for (index, c) in centres.iter().enumerate() {
        for mu in [0.3_f32, 0.5, 0.8] {
            let mut cfg = GraspConfig::default();
            cfg.contact.friction = mu;
            for yaw_step in 0..12 {
                for (dy, dz) in [(0.0, 0.0), (0.006, 0.0), (-0.004, 0.008), (0.01, -0.006)] {
                    let yaw = yaw_step as f32 * 15_f32.to_radians();
                    let axis = [yaw.cos(), yaw.sin(), 0.0];
                    let centre = [c[0] - yaw.sin() * dy, c[1] + yaw.cos() * dy, c[2] + dz];
                    let Some(grasp) = JawGrasp::top_down(centre, axis) else {
                        continue;
                    };
                    let Some(wrenches) = jaw_wrench_set(&scene, index, &grasp, &cfg, &fc)? else {
                        continue;
                    };
                    let epsilon = wrench_hull_epsilon(&wrenches)?;
                    let line = serde_json::json!({
                        "object": index, "friction": mu, "grasp": grasp,
                        "wrenches": wrenches, "epsilon": epsilon,
                    });
                    println!("{line}");
                }
            }
        }
    }
    Ok(())
}
