//! Shared checks of the fuzz targets.

use budge_host::cloud::Cloud;

/// The invariants `Cloud` documents: `width * height` points in raster order, no invalid
/// entries in an unorganised cloud, per-point channels as long as the points, finite points.
pub fn check_cloud(cloud: &Cloud) {
    assert_eq!(
        cloud.width.checked_mul(cloud.height),
        Some(cloud.points_cam.len()),
        "raster {} x {} holds {} points",
        cloud.width,
        cloud.height,
        cloud.points_cam.len()
    );
    if !cloud.is_organised() {
        assert!(
            cloud.points_cam.iter().all(Option::is_some),
            "unorganised cloud with holes"
        );
    }
    if let Some(n) = &cloud.normals_cam {
        assert_eq!(n.len(), cloud.points_cam.len(), "normals");
    }
    if let Some(c) = &cloud.confidence {
        assert_eq!(c.len(), cloud.points_cam.len(), "confidence");
    }
    for p in cloud.points_cam.iter().flatten() {
        assert!(p.iter().all(|v| v.is_finite()), "non-finite point {p:?}");
    }
}
