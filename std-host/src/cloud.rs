//! Point clouds as the host sees them, before they reach the core.
//!
//! One type serves real PhoXi scans and simulated renders (`budge-sim` camera), so the
//! simulator exercises exactly the host path.

/// Pinhole intrinsics of a depth camera, pixels. A PhoXi M at 1032 x 772 has fx = fy ~ 1122.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intrinsics {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Focal length along x, pixels.
    pub fx: f64,
    /// Focal length along y, pixels.
    pub fy: f64,
    /// Principal point x, pixels.
    pub cx: f64,
    /// Principal point y, pixels.
    pub cy: f64,
}

/// Rigid transform from the camera frame to the bin frame, metres (row-major 4 x 4, last row
/// 0 0 0 1). The bin frame has z up and the floor at z = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraToBin {
    /// Row-major homogeneous matrix.
    pub matrix: [[f64; 4]; 4],
}

impl CameraToBin {
    /// The identity: camera frame and bin frame coincide.
    pub const IDENTITY: Self = Self {
        matrix: [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
    };

    /// Maps a camera-frame point (metres) to the bin frame (metres).
    pub fn apply(&self, p_cam: [f64; 3]) -> [f64; 3] {
        let m = &self.matrix;
        let mut out = [0.0; 3];
        for (r, o) in out.iter_mut().enumerate() {
            *o = m[r][0] * p_cam[0] + m[r][1] * p_cam[1] + m[r][2] * p_cam[2] + m[r][3];
        }
        out
    }
}

/// A point cloud in the camera frame, metres (converted once at the io edge).
///
/// Organised clouds (`height > 1`) hold `width * height` points in raster order, row by row;
/// an invalid pixel (PhoXi writes it as 0, 0, 0) is stored as `None`. Unorganised clouds have
/// `height == 1` and no `None` entries.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Cloud {
    /// Raster width (number of points for an unorganised cloud).
    pub width: usize,
    /// Raster height; 1 for an unorganised cloud.
    pub height: usize,
    /// Points in the camera frame, metres; `None` where the sensor saw nothing.
    pub points_cam: Vec<Option<[f32; 3]>>,
    /// Per-point normals in the camera frame, unit length, if the file carried them.
    pub normals_cam: Option<Vec<[f32; 3]>>,
    /// Per-point confidence as the sensor reports it, if the file carried it.
    pub confidence: Option<Vec<f32>>,
    /// The camera's intrinsics, if the file carried them (PhoXi `camera_matrix`).
    pub intrinsics: Option<Intrinsics>,
}

impl Cloud {
    /// True when the cloud is a raster whose pixels know their neighbours.
    pub fn is_organised(&self) -> bool {
        self.height > 1
    }

    /// Number of valid points.
    pub fn valid_count(&self) -> usize {
        self.points_cam.iter().filter(|p| p.is_some()).count()
    }
}
