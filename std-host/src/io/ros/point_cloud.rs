//! `sensor_msgs/msg/PointCloud2`: decoded with its `data` borrowed from the message, and its
//! x, y, z fields read into a camera-frame cloud in metres.

use super::{header, Cdr, Header, MessageError};
use crate::cloud::Cloud;
use crate::io::{compact_unorganised, to_metres, Units};

/// `sensor_msgs/msg/PointField`.
#[derive(Clone, Debug, PartialEq)]
pub struct PointField {
    /// Field name (`x`, `y`, `z`, `rgb`, ...).
    pub name: String,
    /// Byte offset in the point.
    pub offset: u32,
    /// Type code: 1 i8, 2 u8, 3 i16, 4 u16, 5 i32, 6 u32, 7 f32, 8 f64.
    pub datatype: u8,
    /// Elements in the field.
    pub count: u32,
}

/// `sensor_msgs/msg/PointCloud2`, its `data` borrowed from the message bytes.
#[derive(Clone, Debug, PartialEq)]
pub struct PointCloud2<'a> {
    /// Stamp and frame.
    pub header: Header,
    /// Rows (1 for an unorganised cloud).
    pub height: u32,
    /// Points per row.
    pub width: u32,
    /// Fields of each point.
    pub fields: Vec<PointField>,
    /// Multi-byte values big-endian.
    pub is_bigendian: bool,
    /// Bytes per point.
    pub point_step: u32,
    /// Bytes per row.
    pub row_step: u32,
    /// The points.
    pub data: &'a [u8],
    /// No invalid (NaN) points.
    pub is_dense: bool,
}

/// Decodes a `sensor_msgs/msg/PointCloud2` message.
pub fn decode_point_cloud2(bytes: &[u8]) -> Result<PointCloud2<'_>, MessageError> {
    let mut c = Cdr::new(bytes)?;
    let header = header(&mut c)?;
    let height = c.u32("height")?;
    let width = c.u32("width")?;
    // A PointField takes at least 4 (name) + 4 + 1 + 4 bytes.
    let n = c.count(13, "fields")?;
    let mut fields = Vec::with_capacity(n);
    for _ in 0..n {
        fields.push(PointField {
            name: c.string("fields.name")?,
            offset: c.u32("fields.offset")?,
            datatype: c.u8("fields.datatype")?,
            count: c.u32("fields.count")?,
        });
    }
    let is_bigendian = c.u8("is_bigendian")? != 0;
    let point_step = c.u32("point_step")?;
    let row_step = c.u32("row_step")?;
    let len = c.count(1, "data")?;
    let data = c.take(len, 1, "data")?;
    let is_dense = c.u8("is_dense")? != 0;
    Ok(PointCloud2 {
        header,
        height,
        width,
        fields,
        is_bigendian,
        point_step,
        row_step,
        data,
        is_dense,
    })
}

/// Bytes of one element of a PointField type code.
fn datatype_size(t: u8) -> Option<usize> {
    Some(match t {
        1 | 2 => 1,
        3 | 4 => 2,
        5..=7 => 4,
        8 => 8,
        _ => return None,
    })
}

impl PointCloud2<'_> {
    /// The cloud in the camera frame, metres: organised (`height > 1`) clouds keep their
    /// raster with NaN (or all-zero) points missing; fields in any order, extra fields and
    /// padding ignored; x, y, z float32 or float64, either byte order; `units` as for PLY
    /// (the Photoneo driver publishes metres).
    pub fn to_cloud(&self, units: Units) -> Result<Cloud, MessageError> {
        let invalid = |m: String| MessageError::Invalid(m);
        let (w, h) = (self.width as usize, self.height as usize);
        let step = self.point_step as usize;
        let row = self.row_step as usize;
        let mut axes = [(0usize, 0u8); 3];
        for (a, name) in ["x", "y", "z"].iter().enumerate() {
            let f = self
                .fields
                .iter()
                .find(|f| f.name == *name)
                .ok_or_else(|| {
                    invalid(format!(
                        "no `{name}` field (fields: {})",
                        self.field_names()
                    ))
                })?;
            if !matches!(f.datatype, 7 | 8) {
                return Err(invalid(format!(
                    "field `{name}` has datatype {} (x, y, z must be float32 = 7 or float64 = 8)",
                    f.datatype
                )));
            }
            let size = datatype_size(f.datatype).unwrap_or(4);
            if f.offset as usize + size > step {
                return Err(invalid(format!(
                    "field `{name}` at offset {} does not fit the point_step {step}",
                    f.offset
                )));
            }
            axes[a] = (f.offset as usize, f.datatype);
        }
        if w.checked_mul(step).is_none_or(|b| b > row) {
            return Err(invalid(format!(
                "row_step {row} is less than width {w} x point_step {step}"
            )));
        }
        let needed = if h == 0 {
            0
        } else {
            row.saturating_mul(h - 1).saturating_add(w * step)
        };
        if needed > self.data.len() {
            return Err(invalid(format!(
                "{h} rows of row_step {row} need {needed} bytes of data but the message holds {}",
                self.data.len()
            )));
        }
        if w == 0 || h == 0 {
            return Err(invalid(format!("an empty cloud ({w} x {h})")));
        }
        // Decoded straight into the cloud at the scale given; with `Units::Auto` at 1, then
        // scaled in place once the ranges decide (the same products: x * 1 is x).
        let given = match units {
            Units::Auto => 1.0,
            u => u.scale_for(core::iter::empty()),
        };
        let mut points_cam = Vec::with_capacity(w * h);
        let rows = (0..h).map(|r| &self.data[r * row..r * row + w * step]);
        let offsets = axes.map(|(off, _)| off);
        match (axes.map(|(_, t)| t), self.is_bigendian) {
            ([7, 7, 7], false) => {
                decode_points::<false, false>(rows, step, offsets, given, &mut points_cam);
            }
            ([7, 7, 7], true) => {
                decode_points::<false, true>(rows, step, offsets, given, &mut points_cam);
            }
            ([8, 8, 8], false) => {
                decode_points::<true, false>(rows, step, offsets, given, &mut points_cam);
            }
            ([8, 8, 8], true) => {
                decode_points::<true, true>(rows, step, offsets, given, &mut points_cam);
            }
            (types, big) => {
                for line in rows {
                    for p in line.chunks_exact(step) {
                        let mut xyz = [0.0; 3];
                        for ((v, &off), &t) in xyz.iter_mut().zip(&offsets).zip(&types) {
                            *v = match (t, big) {
                                (8, false) => axis::<true, false>(p, off),
                                (8, true) => axis::<true, true>(p, off),
                                (_, false) => axis::<false, false>(p, off),
                                (_, true) => axis::<false, true>(p, off),
                            };
                        }
                        points_cam.push(to_metres(xyz, given));
                    }
                }
            }
        }
        if units == Units::Auto {
            let scale = units.scale_for(points_cam.iter().flatten().copied());
            if scale != 1.0 {
                for p in points_cam.iter_mut().flatten() {
                    *p = p.map(|v| v * scale);
                }
            }
        }
        let mut cloud = Cloud {
            width: w,
            height: h,
            points_cam,
            ..Cloud::default()
        };
        compact_unorganised(&mut cloud);
        if cloud.valid_count() == 0 {
            return Err(invalid("the cloud holds no valid point".into()));
        }
        Ok(cloud)
    }

    /// The field names, comma-separated, for messages.
    pub fn field_names(&self) -> String {
        let names: Vec<&str> = self.fields.iter().map(|f| f.name.as_str()).collect();
        names.join(", ")
    }
}

/// One coordinate at byte `off` of a point: float64 (narrowed) or float32, either order.
/// The caller has checked that the field fits the point.
#[inline]
fn axis<const F64: bool, const BIG: bool>(p: &[u8], off: usize) -> f32 {
    if F64 {
        let b: [u8; 8] = p[off..off + 8].try_into().unwrap_or_default();
        #[allow(clippy::cast_possible_truncation)]
        let v = (if BIG {
            f64::from_be_bytes(b)
        } else {
            f64::from_le_bytes(b)
        }) as f32;
        v
    } else {
        let b: [u8; 4] = p[off..off + 4].try_into().unwrap_or_default();
        if BIG {
            f32::from_be_bytes(b)
        } else {
            f32::from_le_bytes(b)
        }
    }
}

/// Decodes the points of `rows` (each `step` bytes, x y z at `offsets`, all of one type and
/// byte order) into `out`, missing points as `None`, scaled by `scale`.
fn decode_points<'a, const F64: bool, const BIG: bool>(
    rows: impl Iterator<Item = &'a [u8]>,
    step: usize,
    offsets: [usize; 3],
    scale: f32,
    out: &mut Vec<Option<[f32; 3]>>,
) {
    for line in rows {
        out.extend(line.chunks_exact(step).map(|p| {
            let xyz = offsets.map(|off| axis::<F64, BIG>(p, off));
            to_metres(xyz, scale)
        }));
    }
}
