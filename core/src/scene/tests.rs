use super::*;
use crate::config::ConfigError;

const BIN: Bin = Bin::TOTE;

fn scene() -> Scene<2, 8> {
    Scene::new(BIN, Pusher::default()).unwrap()
}

const BOX: [[f32; 3]; 4] = [
    [0.10, 0.10, 0.04],
    [0.14, 0.10, 0.04],
    [0.14, 0.14, 0.04],
    [0.10, 0.14, 0.04],
];

#[test]
fn a_refused_configuration_is_named() {
    extern crate alloc;
    use alloc::string::ToString;
    let bad = Config {
        push_height_fraction: 0.0,
        ..Config::default()
    };
    let refused = Scene::<2, 8>::with_config(BIN, Pusher::default(), &bad);
    assert_eq!(
        refused,
        Err(SceneError::Config(ConfigError::PushHeightFraction))
    );
    assert!(refused
        .unwrap_err()
        .to_string()
        .contains("push_height_fraction"));
    let s = Scene::<2, 8>::new(BIN, Pusher::default()).unwrap();
    assert_eq!(s.config(), &Config::default());
}

#[test]
fn accepts_a_box() {
    let mut s = scene();
    assert_eq!(s.add_cluster(&BOX), Ok(0));
    assert_eq!(s.len(), 1);
    let c = s.footprints()[0].centroid;
    assert!((c[0] - 0.12).abs() < 1e-6 && (c[1] - 0.12).abs() < 1e-6 && c[2] == 0.04);
}

#[test]
fn every_error_value() {
    let bad_bin = Bin {
        max: [0.0, 0.4],
        ..BIN
    };
    assert_eq!(
        Scene::<2, 8>::new(bad_bin, Pusher::default()),
        Err(SceneError::DegenerateBin)
    );
    let nan_bin = Bin {
        wall_height: f32::NAN,
        ..BIN
    };
    assert_eq!(
        Scene::<2, 8>::new(nan_bin, Pusher::default()),
        Err(SceneError::DegenerateBin)
    );
    let mm_bin = Bin {
        max: [500.0, 400.0],
        ..BIN
    };
    assert_eq!(
        Scene::<2, 8>::new(mm_bin, Pusher::default()),
        Err(SceneError::DegenerateBin)
    );
    // Far from the origin f32 spacing is coarse: refused, not silently quantised.
    for min in [[1.0e6, 1.0e6], [127.6, 0.0], [0.0, -128.3], [-3.0e7, 0.0]] {
        let far = Bin {
            min,
            max: [min[0] + 0.5, min[1] + 0.4],
            wall_height: 0.12,
        };
        assert_eq!(
            Scene::<2, 8>::new(far, Pusher::default()),
            Err(SceneError::BinTooFarFromOrigin),
            "{min:?}"
        );
    }
    let near_limit = Bin {
        min: [127.0, -127.4],
        max: [127.5, -127.0],
        wall_height: 0.12,
    };
    assert!(Scene::<2, 8>::new(near_limit, Pusher::default()).is_ok());
    let thin = Pusher {
        width: 0.0,
        ..Pusher::default()
    };
    assert_eq!(
        Scene::<2, 8>::new(BIN, thin),
        Err(SceneError::DegeneratePusher)
    );
    let huge = Pusher {
        width: 0.45,
        ..Pusher::default()
    };
    assert_eq!(
        Scene::<2, 8>::new(BIN, huge),
        Err(SceneError::PusherDoesNotFit)
    );

    let mut s = scene();
    assert_eq!(
        s.add_cluster(&[]),
        Err(SceneError::EmptyCluster { cluster: 0 })
    );
    assert_eq!(
        s.add_cluster(&[[0.1, 0.1, 0.0]]),
        Err(SceneError::SinglePointCluster { cluster: 0 })
    );
    assert_eq!(
        s.add_cluster(&[[0.1, 0.1, 0.0]; 9]),
        Err(SceneError::TooManyPoints {
            cluster: 0,
            given: 9,
            capacity: 8
        })
    );
    let mut nan = BOX;
    nan[2][1] = f32::NAN;
    assert_eq!(
        s.add_cluster(&nan),
        Err(SceneError::NonFiniteCoordinate {
            cluster: 0,
            point: 2
        })
    );
    let mut inf = BOX;
    inf[3][2] = f32::INFINITY;
    assert_eq!(
        s.add_cluster(&inf),
        Err(SceneError::NonFiniteCoordinate {
            cluster: 0,
            point: 3
        })
    );
    let mut out = BOX;
    out[1][0] = 0.52;
    assert_eq!(
        s.add_cluster(&out),
        Err(SceneError::ClusterOutsideBin {
            cluster: 0,
            point: 1
        })
    );
    let mut below = BOX;
    below[0][2] = -0.01;
    assert_eq!(
        s.add_cluster(&below),
        Err(SceneError::ClusterOutsideBin {
            cluster: 0,
            point: 0
        })
    );
    assert_eq!(
        s.add_cluster(&[[0.1, 0.1, 0.0], [0.1, 0.1, 0.03]]),
        Err(SceneError::DegenerateCluster { cluster: 0 })
    );
    // None of the refusals changed the scene.
    assert!(s.is_empty());
    s.add_cluster(&BOX).unwrap();
    s.add_cluster(&BOX).unwrap();
    assert_eq!(
        s.add_cluster(&BOX),
        Err(SceneError::TooManyClusters { capacity: 2 })
    );
    assert_eq!(s.len(), 2);
}

#[test]
fn a_refused_cluster_leaves_a_non_empty_scene_unchanged() {
    let mut s: Scene<3, 8> = Scene::new(BIN, Pusher::default()).unwrap();
    s.add_cluster(&BOX).unwrap();
    let before = s.clone();
    let mut nan = BOX;
    nan[3][0] = f32::NAN;
    let mut out = BOX;
    out[2][1] = 0.45;
    let refused: [&[[f32; 3]]; 6] = [
        &[],
        &[[0.1, 0.1, 0.0]],
        &[[0.1, 0.1, 0.0]; 9],
        &nan,
        &out,
        &[[0.1, 0.1, 0.0], [0.1, 0.1, 0.03]],
    ];
    for points in refused {
        let error = s.add_cluster(points).unwrap_err();
        assert!(
            matches!(
                error,
                SceneError::EmptyCluster { cluster: 1 }
                    | SceneError::SinglePointCluster { cluster: 1 }
                    | SceneError::TooManyPoints { cluster: 1, .. }
                    | SceneError::NonFiniteCoordinate { cluster: 1, .. }
                    | SceneError::ClusterOutsideBin { cluster: 1, .. }
                    | SceneError::DegenerateCluster { cluster: 1 }
            ),
            "{error:?}"
        );
        assert_eq!(s, before);
    }
    // The next accepted cluster still gets the next index.
    assert_eq!(s.add_cluster(&BOX), Ok(1));
}

#[test]
fn the_coordinate_limit_keeps_the_stated_resolution() {
    let below = f32::from_bits(MAX_COORDINATE.to_bits() - 1);
    let spacing = MAX_COORDINATE - below;
    assert!(spacing <= COORDINATE_RESOLUTION, "{spacing}");
    let above = f32::from_bits(MAX_COORDINATE.to_bits() + 1) - MAX_COORDINATE;
    assert!(above > COORDINATE_RESOLUTION, "{above}");
}

#[test]
fn each_bin_limit_is_checked_on_its_own() {
    let refused = |bin: Bin| Scene::<2, 8>::new(bin, Pusher::default()).err();
    let at = |min: [f32; 2], max: [f32; 2], wall_height: f32| Bin {
        min,
        max,
        wall_height,
    };
    // An infinite corner with a finite wall is degenerate, not merely far, also when it
    // makes a side negative infinite (which passes the size checks).
    assert_eq!(
        refused(at([0.0; 2], [f32::NEG_INFINITY, 0.4], 0.12)),
        Some(SceneError::DegenerateBin)
    );
    assert_eq!(
        refused(at([f32::NEG_INFINITY, 0.0], [0.5, 0.4], 0.12)),
        Some(SceneError::DegenerateBin)
    );
    // Wall height: above zero and at most MAX_BIN_SIDE.
    assert_eq!(
        refused(at([0.0; 2], [0.5, 0.4], 0.0)),
        Some(SceneError::DegenerateBin)
    );
    assert_eq!(
        refused(at([0.0; 2], [0.5, 0.4], 10.5)),
        Some(SceneError::DegenerateBin)
    );
    assert_eq!(refused(at([0.0; 2], [0.5, 0.4], 10.0)), None);
    // Each side at most MAX_BIN_SIDE, the other one fine.
    assert_eq!(
        refused(at([0.0; 2], [10.5, 0.4], 0.12)),
        Some(SceneError::DegenerateBin)
    );
    assert_eq!(
        refused(at([0.0; 2], [0.5, 10.5], 0.12)),
        Some(SceneError::DegenerateBin)
    );
    // A corner 3 mm short of MAX_COORDINATE is within OUTSIDE_TOLERANCE of it: refused.
    assert_eq!(
        refused(at([127.0, 0.0], [127.997, 0.4], 0.12)),
        Some(SceneError::BinTooFarFromOrigin)
    );
    assert_eq!(refused(at([127.0, 0.0], [127.99, 0.4], 0.12)), None);
}

#[test]
fn a_cluster_of_exactly_p_points_is_accepted() {
    let mut s = scene();
    let mut eight = [[0.0; 3]; 8];
    for (k, p) in eight.iter_mut().enumerate() {
        *p = [0.1 + 0.01 * k as f32, 0.1 + 0.005 * (k % 3) as f32, 0.02];
    }
    assert_eq!(s.add_cluster(&eight), Ok(0));
    assert_eq!(s.footprints()[0].point_count, 8);
}

#[test]
fn heights_from_the_tolerance_below_the_floor_to_half_a_metre_above_the_walls() {
    // Tote walls 0.12 m high: z from -0.005 to 0.62 m is accepted, beyond either refused.
    let top = BIN.wall_height + MAX_HEIGHT_ABOVE_WALLS;
    let heights = [
        (-OUTSIDE_TOLERANCE, true),
        (-0.0051, false),
        (top, true),
        (0.621, false),
    ];
    for (z, ok) in heights {
        let mut s = scene();
        let points = [[0.1, 0.1, z], [0.2, 0.1, 0.02]];
        let expected = if ok {
            Ok(0)
        } else {
            Err(SceneError::ClusterOutsideBin {
                cluster: 0,
                point: 0,
            })
        };
        assert_eq!(s.add_cluster(&points), expected, "z = {z}");
    }
}

#[test]
fn from_clusters_is_new_then_add_cluster_in_order() {
    let other = BOX.map(|p| [p[0] + 0.2, p[1], 0.06]);
    let clusters: [&[[f32; 3]]; 2] = [&BOX, &other];
    let built = Scene::<2, 8>::from_clusters(BIN, Pusher::default(), clusters).unwrap();
    let mut by_hand = scene();
    by_hand.add_cluster(&BOX).unwrap();
    by_hand.add_cluster(&other).unwrap();
    assert_eq!(built, by_hand);
    assert_eq!(built.bin(), &BIN);
    assert_eq!(built.pusher(), &Pusher::default());
    assert_eq!(built.footprints().len(), 2);
    assert_eq!(built.footprints()[1].top_height, 0.06);
    assert_eq!(
        Scene::<2, 8>::from_clusters(BIN, Pusher::default(), [&BOX[..1]]),
        Err(SceneError::SinglePointCluster { cluster: 0 })
    );
}

#[test]
fn a_pusher_as_wide_as_the_bins_narrow_side_fits() {
    let exact = Pusher {
        width: 0.4,
        ..Pusher::default()
    };
    assert!(Scene::<2, 8>::new(BIN, exact).is_ok());
    let wider = Pusher {
        width: 0.401,
        ..Pusher::default()
    };
    assert_eq!(
        Scene::<2, 8>::new(BIN, wider),
        Err(SceneError::PusherDoesNotFit)
    );
}

#[test]
fn errors_read_as_text() {
    extern crate alloc;
    use alloc::string::ToString;
    assert_eq!(
        SceneError::TooManyPoints {
            cluster: 3,
            given: 9,
            capacity: 8
        }
        .to_string(),
        "cluster 3 has 9 points, more than the capacity of 8"
    );
    assert_eq!(
        SceneError::ClusterOutsideBin {
            cluster: 1,
            point: 4
        }
        .to_string(),
        "cluster 1 point 4 lies outside the bin"
    );
    assert_eq!(
        SceneError::BinTooFarFromOrigin.to_string(),
        "bin corner lies 128 m or more from the origin, where f32 coordinates are coarser \
         than 0.00001 m"
    );
}

#[test]
fn points_within_the_tolerance_past_each_wall_are_kept_and_beyond_it_refused() {
    // Tote 0.5 x 0.4 m at the origin; tolerance 5 mm past each of the four walls.
    let beyond = [[-0.006, 0.2], [0.506, 0.2], [0.2, -0.006], [0.2, 0.406]];
    let within = [[-0.004, 0.2], [0.504, 0.2], [0.2, -0.004], [0.2, 0.404]];
    for (out, inside) in beyond.iter().zip(&within) {
        let mut s = scene();
        let cluster = |p: &[f32; 2]| [[p[0], p[1], 0.02], [0.25, 0.2, 0.02]];
        assert_eq!(
            s.add_cluster(&cluster(out)),
            Err(SceneError::ClusterOutsideBin {
                cluster: 0,
                point: 0
            }),
            "{out:?}"
        );
        assert_eq!(s.add_cluster(&cluster(inside)), Ok(0), "{inside:?}");
    }
}

#[test]
fn points_just_inside_the_tolerance_are_kept() {
    let mut s = scene();
    let mut edge = BOX;
    edge[1][0] = 0.5 + OUTSIDE_TOLERANCE * 0.5;
    assert_eq!(s.add_cluster(&edge), Ok(0));
}

#[test]
fn a_scene_keeps_the_configuration_it_was_built_for() {
    let config = Config {
        push_height_fraction: 0.5,
        collision_margin: 0.004,
        ..Config::default()
    };
    let s = Scene::<2, 8>::with_config(BIN, Pusher::default(), &config).unwrap();
    assert_eq!(s.config(), &config);
}

#[test]
fn one_point_outside_is_refused_whatever_the_clusters_size() {
    // Clusters of two to five points, each with its last point 1 cm past the +x wall: every
    // one is refused naming that point, and the scene stays empty.
    for n in 2..=5 {
        let mut points = [[0.2, 0.2, 0.04]; 5];
        for (k, p) in points.iter_mut().enumerate() {
            p[0] += 0.01 * k as f32;
        }
        points[n - 1][0] = 0.51;
        let mut s = scene();
        assert_eq!(
            s.add_cluster(&points[..n]),
            Err(SceneError::ClusterOutsideBin {
                cluster: 0,
                point: n - 1
            }),
            "{n} points"
        );
        assert!(s.is_empty());
    }
}
