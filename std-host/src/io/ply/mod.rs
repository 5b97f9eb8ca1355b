//! PLY: PhoXi exports (organised raster, millimetres, (0, 0, 0) = no return) and plain
//! unorganised point clouds, ASCII or binary, through the maintained `ply-rs-bw` crate.
//!
//! A PhoXi export is recognised by its header comment
//! `Photoneo PLY PointCloud ( Width = W; Height = H)` or by a `phoxi_frame_params` element
//! (`frame_width`, `frame_height`); its vertices are the W x H raster in row order. Vertex
//! properties read: `x y z` (required), `nx ny nz`, `Confidence32`; others (`red green blue`,
//! `Texture32`, `Depth32`, ...) are accepted and ignored. `camera_matrix` (`cm0..cm8`,
//! row-major K) becomes the cloud's intrinsics.
//!
//! Here: the header, its PhoXi and PCL records and the read; the vertex rows are decoded in
//! `rows`, PhoXi-style files written in `write`.

use std::io::{BufRead, BufReader};
use std::path::Path;

use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{DefaultElement, Encoding, PropertyAccess, PropertyAccessResult};

mod rows;
mod write;

pub use write::{write_phoxi_ply, write_phoxi_ply_file};

use super::{at, compact_unorganised, open_file, FileError, ReadError, Units};
use crate::cloud::{Cloud, Intrinsics};
use rows::{binary_stride, read_binary_vertices, Counted, Vertex, Vertices};

/// PLY payload encoding for the writer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlyEncoding {
    /// Text, one vertex per line.
    Ascii,
    /// Binary little-endian (what PhoXi Control writes by default).
    BinaryLittleEndian,
}

/// Marker comment PhoXi Control writes; the reader also parses W and H from it.
const PHOXI_COMMENT: &str = "Photoneo PLY PointCloud";

/// A one-record element of named scalars (camera_matrix, phoxi_frame_params, ...).
#[derive(Clone, Debug, Default)]
struct Record {
    values: Vec<(String, f64)>,
}

impl Record {
    fn get(&self, key: &str) -> Option<f64> {
        self.values.iter().find(|(k, _)| k == key).map(|(_, v)| *v)
    }
}

impl PropertyAccess for Record {
    fn new() -> Self {
        Self::default()
    }
    fn set_property(
        &mut self,
        key: &str,
        property: ply_rs_bw::ply::Property,
    ) -> PropertyAccessResult {
        use ply_rs_bw::ply::Property as P;
        let v = match property {
            P::Char(v) => f64::from(v),
            P::UChar(v) => f64::from(v),
            P::Short(v) => f64::from(v),
            P::UShort(v) => f64::from(v),
            P::Int(v) => f64::from(v),
            P::UInt(v) => f64::from(v),
            P::Float(v) => f64::from(v),
            P::Double(v) => v,
            _ => return PropertyAccessResult::Ignored,
        };
        self.values.push((key.to_owned(), v));
        PropertyAccessResult::Set
    }
    #[allow(clippy::cast_possible_truncation)]
    fn get_float(&self, key: &str) -> Option<f32> {
        self.get(key).map(|v| v as f32)
    }
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    fn get_uint(&self, key: &str) -> Option<u32> {
        self.get(key).map(|v| v as u32)
    }
}

/// One cell of PCL's `range_grid`: the vertex seen at this pixel, if any (the list
/// `vertex_indices` holds zero or one index).
#[derive(Clone, Copy, Debug, Default)]
struct RangeCell {
    vertex: Option<i64>,
}

impl PropertyAccess for RangeCell {
    fn new() -> Self {
        Self::default()
    }
    fn set_property(
        &mut self,
        key: &str,
        property: ply_rs_bw::ply::Property,
    ) -> PropertyAccessResult {
        use ply_rs_bw::ply::Property as P;
        if key != "vertex_indices" {
            return PropertyAccessResult::Ignored;
        }
        self.vertex = match property {
            P::ListInt(v) => v.first().map(|&i| i64::from(i)),
            P::ListUInt(v) => v.first().map(|&i| i64::from(i)),
            P::ListShort(v) => v.first().map(|&i| i64::from(i)),
            P::ListUShort(v) => v.first().map(|&i| i64::from(i)),
            P::ListChar(v) => v.first().map(|&i| i64::from(i)),
            P::ListUChar(v) => v.first().map(|&i| i64::from(i)),
            _ => return PropertyAccessResult::Ignored,
        };
        PropertyAccessResult::Set
    }
}

/// PCL's organised PLY header lines `obj_info num_cols W` and `obj_info num_rows H`.
fn pcl_raster(obj_infos: &[String]) -> Option<(usize, usize)> {
    let value = |key: &str| {
        obj_infos.iter().find_map(|o| {
            let mut it = o.split_whitespace();
            (it.next()? == key).then(|| it.next()?.parse::<usize>().ok())?
        })
    };
    Some((value("num_cols")?, value("num_rows")?))
}

/// Parses "Photoneo PLY PointCloud ( Width = 2064; Height = 1544)".
fn parse_phoxi_comment(c: &str) -> Option<(usize, usize)> {
    if !c.contains(PHOXI_COMMENT) {
        return None;
    }
    let number_after = |key: &str| -> Option<usize> {
        let rest = &c[c.find(key)? + key.len()..];
        let rest = rest.trim_start().strip_prefix('=')?.trim_start();
        let end = rest
            .find(|ch: char| !ch.is_ascii_digit())
            .unwrap_or(rest.len());
        rest[..end].parse().ok()
    };
    Some((number_after("Width")?, number_after("Height")?))
}

fn ply_err(e: impl core::fmt::Display) -> ReadError {
    // ply-rs messages can span lines; keep the report one sentence.
    ReadError::Ply(e.to_string().replace(['\n', '\t'], " "))
}

/// Reads a PLY point cloud from bytes, guessing units (PhoXi exports are millimetres).
pub fn read_ply(bytes: &[u8]) -> Result<Cloud, ReadError> {
    read_ply_with_units(bytes, Units::Auto)
}

/// Reads a PLY point cloud from bytes with the given units.
///
/// Organised PhoXi rasters keep every pixel (invalid ones as `None`); plain clouds keep only
/// valid points. Coordinates come out in metres, camera frame.
pub fn read_ply_with_units(bytes: &[u8], units: Units) -> Result<Cloud, ReadError> {
    read_ply_from(bytes, bytes.len() as u64, units)
}

/// Reads a PLY point cloud of `len` bytes from `input` (a file read as it is decoded, or
/// bytes in memory), as [`read_ply_with_units`] does.
pub fn read_ply_from<R: BufRead>(input: R, len: u64, units: Units) -> Result<Cloud, ReadError> {
    let mut reader = Reader::new(Counted {
        inner: input,
        consumed: 0,
    });
    let vparser = Parser::<Vertex>::new();
    let header = vparser.read_header(&mut reader).map_err(ply_err)?;

    // Refuse a header that promises more binary data than follows, before reading any.
    if header.encoding != Encoding::Ascii {
        let available = len.saturating_sub(reader.get_ref().consumed);
        let mut declared: u64 = 0;
        let mut exact = true;
        for e in header.elements.values() {
            match binary_stride(e) {
                Some(s) => {
                    declared = declared.saturating_add(s.saturating_mul(e.count as u64));
                }
                None => exact = false,
            }
        }
        if declared > available {
            return Err(ReadError::Truncated {
                what: if exact {
                    "element data".into()
                } else {
                    "fixed-size element data".into()
                },
                declared,
                available,
            });
        }
    }

    let vdef = header
        .elements
        .get("vertex")
        .ok_or_else(|| ReadError::Missing("the `vertex` element".into()))?;
    for axis in ["x", "y", "z"] {
        if !vdef.properties.contains_key(axis) {
            return Err(ReadError::Missing(format!("the vertex property `{axis}`")));
        }
    }
    let has_normals = ["nx", "ny", "nz"]
        .iter()
        .all(|k| vdef.properties.contains_key(*k));
    let has_conf = vdef.properties.contains_key("Confidence32");

    let rparser = Parser::<Record>::new();
    let dparser = Parser::<DefaultElement>::new();
    // The units, when the header already tells them (a PhoXi comment means millimetres):
    // the points are scaled as they are decoded.
    let phoxi_comment = header
        .comments
        .iter()
        .any(|c| parse_phoxi_comment(c).is_some());
    let units_in_header = units != Units::Auto || phoxi_comment;
    let early_scale = match units {
        Units::Millimetres => 1e-3,
        Units::Metres => 1.0,
        Units::Auto if phoxi_comment => 1e-3,
        Units::Auto => 1.0,
    };
    let mut vertices = Vertices::with_capacity(0, has_normals, has_conf);
    let mut camera: Option<Record> = None;
    let mut frame: Option<Record> = None;
    let mut range_grid: Option<Vec<RangeCell>> = None;
    for e in header.elements.values() {
        match e.name.as_str() {
            "vertex" => {
                let fast = read_binary_vertices(
                    reader.get_mut(),
                    e,
                    header.encoding,
                    has_normals,
                    has_conf,
                    early_scale,
                )?;
                vertices = match fast {
                    Some(v) => v,
                    None => Vertices::from_parsed(
                        &vparser
                            .read_payload_for_element(&mut reader, e, &header)
                            .map_err(ply_err)?,
                        has_normals,
                        has_conf,
                        early_scale,
                    ),
                };
            }
            "camera_matrix" | "phoxi_frame_params" | "distortion_matrix" => {
                let mut recs = rparser
                    .read_payload_for_element(&mut reader, e, &header)
                    .map_err(ply_err)?;
                let first = if recs.is_empty() {
                    None
                } else {
                    Some(recs.swap_remove(0))
                };
                match e.name.as_str() {
                    "camera_matrix" => camera = first,
                    "phoxi_frame_params" => frame = first,
                    _ => {}
                }
            }
            "range_grid" => {
                range_grid = Some(
                    Parser::<RangeCell>::new()
                        .read_payload_for_element(&mut reader, e, &header)
                        .map_err(ply_err)?,
                );
            }
            _ => {
                // Faces or vendor elements: parsed to stay in step with the payload, then dropped.
                dparser
                    .read_payload_for_element(&mut reader, e, &header)
                    .map_err(ply_err)?;
            }
        }
    }

    let raster = header
        .comments
        .iter()
        .find_map(|c| parse_phoxi_comment(c))
        .or_else(|| {
            let f = frame.as_ref()?;
            Some((
                f64_to_usize(f.get("frame_width")?)?,
                f64_to_usize(f.get("frame_height")?)?,
            ))
        });
    let phoxi = raster.is_some();
    // PCL's organised PLY (`PLYWriter` without camera element): the raster size in
    // `obj_info`, the valid points as vertices and, per pixel, a `range_grid` cell naming
    // its vertex; without the grid, the vertices are the raster in row order.
    let pcl = if phoxi {
        None
    } else {
        pcl_raster(&header.obj_infos).filter(|&(_, h)| h > 1)
    };
    if let (Some((w, h)), Some(grid)) = (pcl, &range_grid) {
        let expected = (w as u64).saturating_mul(h as u64);
        if expected != grid.len() as u64 || w == 0 {
            return Err(ReadError::RasterMismatch {
                width: w,
                height: h,
                expected,
                found: grid.len() as u64,
            });
        }
        let n = vertices.points.len();
        let mut cells = Vec::with_capacity(grid.len());
        for (pixel, cell) in grid.iter().enumerate() {
            cells.push(match cell.vertex {
                None => None,
                Some(i) => match usize::try_from(i).ok().filter(|&i| i < n) {
                    Some(i) => Some(i),
                    None => {
                        return Err(ReadError::Invalid(format!(
                            "range_grid cell {pixel} names vertex {i} of {n}"
                        )))
                    }
                },
            });
        }
        // Missing pixels: no point, NaN normals, confidence 0.
        vertices = Vertices {
            points: cells
                .iter()
                .map(|c| c.and_then(|i| vertices.points[i]))
                .collect(),
            normals: vertices.normals.map(|v| {
                cells
                    .iter()
                    .map(|c| c.map_or([f32::NAN; 3], |i| v[i]))
                    .collect()
            }),
            conf: vertices
                .conf
                .map(|v| cells.iter().map(|c| c.map_or(0.0, |i| v[i])).collect()),
            scale: vertices.scale,
        };
    }
    let raster = raster.or(pcl);

    let (width, height) = match raster {
        Some((w, h)) => {
            let expected = (w as u64).saturating_mul(h as u64);
            if expected != vertices.points.len() as u64 || w == 0 || h == 0 {
                return Err(ReadError::RasterMismatch {
                    width: w,
                    height: h,
                    expected,
                    found: vertices.points.len() as u64,
                });
            }
            (w, h)
        }
        None => (vertices.points.len(), 1),
    };

    let units = if phoxi && units == Units::Auto {
        Units::Millimetres
    } else {
        units
    };
    let Vertices {
        points: mut points_cam,
        normals,
        conf,
        scale: applied,
    } = vertices;
    if !units_in_header {
        // Units the header did not tell: from a `phoxi_frame_params` element or the points,
        // applied now (the points are still in file units).
        let scale = units.scale_for(points_cam.iter().flatten().copied());
        if scale != 1.0 {
            for p in points_cam.iter_mut().flatten() {
                *p = [p[0] * scale, p[1] * scale, p[2] * scale];
            }
        }
    } else {
        debug_assert_eq!(applied, units.scale_for(core::iter::empty()));
    }
    let intrinsics = match camera {
        Some(k) => Some(intrinsics_from_camera_matrix(&k, width, height)?),
        None => None,
    };
    let mut cloud = Cloud {
        width,
        height,
        points_cam,
        normals_cam: normals,
        confidence: conf,
        intrinsics,
    };
    compact_unorganised(&mut cloud);
    if cloud.valid_count() == 0 {
        return Err(ReadError::Empty);
    }
    Ok(cloud)
}

#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
fn f64_to_usize(v: f64) -> Option<usize> {
    (v.is_finite() && v >= 0.0 && v <= u32::MAX as f64 && v.fract() == 0.0).then_some(v as usize)
}

fn intrinsics_from_camera_matrix(
    k: &Record,
    width: usize,
    height: usize,
) -> Result<Intrinsics, ReadError> {
    let get = |name: &str| {
        k.get(name)
            .ok_or_else(|| ReadError::Missing(format!("the camera_matrix property `{name}`")))
    };
    let (fx, fy, cx, cy) = (get("cm0")?, get("cm4")?, get("cm2")?, get("cm5")?);
    if !(fx.is_finite() && fy.is_finite() && cx.is_finite() && cy.is_finite()) {
        return Err(ReadError::Invalid("non-finite camera_matrix".into()));
    }
    Ok(Intrinsics {
        width: u32::try_from(width).map_err(|_| ReadError::Invalid("raster too wide".into()))?,
        height: u32::try_from(height).map_err(|_| ReadError::Invalid("raster too tall".into()))?,
        fx,
        fy,
        cx,
        cy,
    })
}

/// Reads a PLY file, naming it in the error.
pub fn read_ply_file(path: &Path, units: Units) -> Result<Cloud, FileError> {
    let (file, len) = open_file(path)?;
    read_ply_from(BufReader::new(file), len, units).map_err(at(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phoxi_comment_is_parsed() {
        assert_eq!(
            parse_phoxi_comment("Photoneo PLY PointCloud ( Width = 2064; Height = 1544)"),
            Some((2064, 1544))
        );
        assert_eq!(parse_phoxi_comment("made by hand"), None);
    }
}
