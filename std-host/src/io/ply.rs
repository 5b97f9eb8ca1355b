//! PLY: PhoXi exports (organised raster, millimetres, (0, 0, 0) = no return) and plain
//! unorganised point clouds, ASCII or binary, through the maintained `ply-rs-bw` crate.
//!
//! A PhoXi export is recognised by its header comment
//! `Photoneo PLY PointCloud ( Width = W; Height = H)` or by a `phoxi_frame_params` element
//! (`frame_width`, `frame_height`); its vertices are the W x H raster in row order. Vertex
//! properties read: `x y z` (required), `nx ny nz`, `Confidence32`; others (`red green blue`,
//! `Texture32`, `Depth32`, ...) are accepted and ignored. `camera_matrix` (`cm0..cm8`,
//! row-major K) becomes the cloud's intrinsics.

use std::io::{BufRead, BufReader, Read, Write};
use std::path::Path;

use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{
    Addable, DefaultElement, ElementDef, Encoding, Header, PropertyAccess, PropertyAccessResult,
    PropertyDef, PropertyType, ScalarType,
};

use super::{at, compact_unorganised, open_file, to_metres, FileError, ReadError, Units};
use crate::cloud::{Cloud, Intrinsics};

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

#[derive(Clone, Copy, Debug, Default)]
struct Vertex {
    p: [f32; 3],
    n: [f32; 3],
    conf: f32,
}

impl Vertex {
    fn set(&mut self, key: &str, v: f32) -> PropertyAccessResult {
        match key {
            "x" => self.p[0] = v,
            "y" => self.p[1] = v,
            "z" => self.p[2] = v,
            "nx" => self.n[0] = v,
            "ny" => self.n[1] = v,
            "nz" => self.n[2] = v,
            "Confidence32" => self.conf = v,
            _ => return PropertyAccessResult::Ignored,
        }
        PropertyAccessResult::Set
    }
}

impl PropertyAccess for Vertex {
    fn new() -> Self {
        Self::default()
    }
    fn set_property(
        &mut self,
        key: &str,
        property: ply_rs_bw::ply::Property,
    ) -> PropertyAccessResult {
        match property.to_f32_lossy() {
            Some(v) => self.set(key, v),
            None => PropertyAccessResult::Ignored,
        }
    }
    fn set_float(&mut self, key: &str, v: f32) -> PropertyAccessResult {
        self.set(key, v)
    }
    #[allow(clippy::cast_possible_truncation)] // coordinates fit f32 by the Cloud contract
    fn set_double(&mut self, key: &str, v: f64) -> PropertyAccessResult {
        self.set(key, v as f32)
    }
    fn get_float(&self, key: &str) -> Option<f32> {
        Some(match key {
            "x" => self.p[0],
            "y" => self.p[1],
            "z" => self.p[2],
            "nx" => self.n[0],
            "ny" => self.n[1],
            "nz" => self.n[2],
            "Confidence32" => self.conf,
            _ => return None,
        })
    }
}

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

fn scalar_size(t: &ScalarType) -> u64 {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

/// Bytes one record of a scalar-only element takes in binary; `None` if it has lists.
fn binary_stride(e: &ElementDef) -> Option<u64> {
    e.properties
        .values()
        .map(|p| match &p.data_type {
            PropertyType::Scalar(s) => Some(scalar_size(s)),
            PropertyType::List(..) => None,
        })
        .sum()
}

/// Where a vertex property goes: the slot of [`Vertex::set`] it fills, or none.
#[derive(Clone, Copy)]
enum Slot {
    P(usize),
    N(usize),
    Conf,
}

fn slot(key: &str) -> Option<Slot> {
    Some(match key {
        "x" => Slot::P(0),
        "y" => Slot::P(1),
        "z" => Slot::P(2),
        "nx" => Slot::N(0),
        "ny" => Slot::N(1),
        "nz" => Slot::N(2),
        "Confidence32" => Slot::Conf,
        _ => return None,
    })
}

/// One scalar at the start of `b` as f32, converted as [`Vertex`]'s property access does.
#[allow(clippy::cast_possible_truncation, clippy::cast_precision_loss)]
fn scalar_f32(t: &ScalarType, b: &[u8], big_endian: bool) -> f32 {
    macro_rules! num {
        ($ty:ty, $n:expr) => {{
            let mut a = [0u8; $n];
            a.copy_from_slice(&b[..$n]);
            if big_endian {
                <$ty>::from_be_bytes(a)
            } else {
                <$ty>::from_le_bytes(a)
            }
        }};
    }
    match t {
        ScalarType::Char => f32::from(num!(i8, 1)),
        ScalarType::UChar => f32::from(num!(u8, 1)),
        ScalarType::Short => f32::from(num!(i16, 2)),
        ScalarType::UShort => f32::from(num!(u16, 2)),
        ScalarType::Int => num!(i32, 4) as f32,
        ScalarType::UInt => num!(u32, 4) as f32,
        ScalarType::Float => num!(f32, 4),
        ScalarType::Double => num!(f64, 8) as f32,
    }
}

/// The vertex element as the cloud's channels, in the file's units: one point per vertex
/// (`None` for PhoXi's (0, 0, 0) and for non-finite ones), normals and confidence when the
/// file has them. Decoded straight into these, with no per-vertex record in between.
struct Vertices {
    points: Vec<Option<[f32; 3]>>,
    normals: Option<Vec<[f32; 3]>>,
    conf: Option<Vec<f32>>,
    /// Metres per file unit already applied to `points` (1 while the units are unknown).
    scale: f32,
}

/// A point from its coordinates' bits, scaled: missing when one is not finite or all three
/// are zero (PhoXi's no-return), as [`to_metres`] decides.
fn point_from_bits(bits: [u32; 3], scale: f32) -> Option<[f32; 3]> {
    const EXPONENT: u32 = 0x7f80_0000;
    let [x, y, z] = bits;
    let not_finite =
        x & EXPONENT == EXPONENT || y & EXPONENT == EXPONENT || z & EXPONENT == EXPONENT;
    let zero = (x | y | z) & !0x8000_0000 == 0;
    if not_finite || zero {
        None
    } else {
        Some([
            f32::from_bits(x) * scale,
            f32::from_bits(y) * scale,
            f32::from_bits(z) * scale,
        ])
    }
}

impl Vertices {
    fn with_capacity(n: usize, normals: bool, conf: bool) -> Self {
        Self {
            points: Vec::with_capacity(n),
            normals: normals.then(|| Vec::with_capacity(n)),
            conf: conf.then(|| Vec::with_capacity(n)),
            scale: 1.0,
        }
    }

    fn push(&mut self, v: &Vertex) {
        self.points.push(to_metres(v.p, self.scale));
        if let Some(n) = &mut self.normals {
            n.push(v.n);
        }
        if let Some(c) = &mut self.conf {
            c.push(v.conf);
        }
    }

    fn from_parsed(parsed: &[Vertex], normals: bool, conf: bool, scale: f32) -> Self {
        let mut out = Self::with_capacity(parsed.len(), normals, conf);
        out.scale = scale;
        for v in parsed {
            out.push(v);
        }
        out
    }
}

/// A byte source that counts the bytes it has handed out: the header's length, for the
/// check that the file holds what the header declares.
struct Counted<R> {
    inner: R,
    consumed: u64,
}

impl<R: Read> Read for Counted<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.consumed += n as u64;
        Ok(n)
    }
}

impl<R: BufRead> BufRead for Counted<R> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        self.inner.fill_buf()
    }
    fn consume(&mut self, n: usize) {
        self.consumed += n as u64;
        self.inner.consume(n);
    }
}

/// Vertex rows decoded per block read: a block of PhoXi rows is 96 KiB, so a file is never
/// held whole.
const BLOCK_ROWS: usize = 8192;

/// The vertex rows of a binary PLY whose vertex properties are all scalars (every PhoXi,
/// PCL and Open3D export), decoded straight from the bytes: the same values as the
/// parser's per-property reads at a fraction of their cost, since a row is fixed-size and
/// only the fields kept are touched; `x y z` as three consecutive floats (PhoXi's layout)
/// are read without any per-field dispatch. Reads the rows from `input` a block at a time;
/// `Ok(None)` (nothing read) for ASCII or lists, left to the parser.
#[allow(clippy::cast_possible_truncation)] // a scalar is at most 8 bytes
fn read_binary_vertices<R: Read>(
    input: &mut R,
    e: &ElementDef,
    enc: Encoding,
    normals: bool,
    conf: bool,
    scale: f32,
) -> Result<Option<Vertices>, ReadError> {
    let big_endian = match enc {
        Encoding::BinaryLittleEndian => false,
        Encoding::BinaryBigEndian => true,
        Encoding::Ascii => return Ok(None),
    };
    let mut fields = Vec::new();
    let mut xyz_at = [None; 3];
    let mut stride = 0usize;
    for (key, p) in &e.properties {
        let PropertyType::Scalar(t) = &p.data_type else {
            return Ok(None);
        };
        if let Some(s) = slot(key) {
            if let (Slot::P(a), ScalarType::Float) = (s, t) {
                xyz_at[a] = Some(stride);
            }
            fields.push((s, stride, t.clone()));
        }
        stride += scalar_size(t) as usize;
    }
    let mut out = Vertices::with_capacity(e.count, normals, conf);
    out.scale = scale;
    if stride == 0 {
        for _ in 0..e.count {
            out.push(&Vertex::default());
        }
        return Ok(Some(out));
    }
    // x y z as consecutive floats, and nothing else kept: decoded without dispatch.
    let xyz = match (xyz_at, &out.normals, &out.conf) {
        ([Some(x), Some(y), Some(z)], None, None) if y == x + 4 && z == x + 8 => Some(x),
        _ => None,
    };
    let mut block = vec![0u8; BLOCK_ROWS.min(e.count) * stride];
    let mut left = e.count;
    while left > 0 {
        let rows = left.min(BLOCK_ROWS);
        let bytes = &mut block[..rows * stride];
        input.read_exact(bytes).map_err(ply_err)?;
        match xyz {
            Some(x) => {
                // Offsets x..x + 12 lie inside every row (they are fields of the stride).
                let decode = |r: &[u8]| {
                    let mut b = [0u8; 12];
                    b.copy_from_slice(&r[x..x + 12]);
                    let word = |k: usize| {
                        let w = [b[k], b[k + 1], b[k + 2], b[k + 3]];
                        if big_endian {
                            u32::from_be_bytes(w)
                        } else {
                            u32::from_le_bytes(w)
                        }
                    };
                    point_from_bits([word(0), word(4), word(8)], scale)
                };
                out.points.extend(bytes.chunks_exact(stride).map(decode));
            }
            None => decode_rows(bytes, stride, &fields, big_endian, &mut out),
        }
        left -= rows;
    }
    Ok(Some(out))
}

/// Fixed-size rows field by field, for any scalar types and order.
fn decode_rows(
    rows: &[u8],
    stride: usize,
    fields: &[(Slot, usize, ScalarType)],
    big_endian: bool,
    out: &mut Vertices,
) {
    for row in rows.chunks_exact(stride) {
        let mut v = Vertex::default();
        for (s, at, t) in fields {
            let x = scalar_f32(t, &row[*at..], big_endian);
            match *s {
                Slot::P(i) => v.p[i] = x,
                Slot::N(i) => v.n[i] = x,
                Slot::Conf => v.conf = x,
            }
        }
        out.push(&v);
    }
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

fn float_prop(name: &str) -> PropertyDef {
    PropertyDef::new(name.to_owned(), PropertyType::Scalar(ScalarType::Float))
}

/// Writes a cloud as a PhoXi-style PLY: coordinates in millimetres, invalid pixels as
/// (0, 0, 0), the `Photoneo PLY PointCloud` comment and `phoxi_frame_params` for organised
/// clouds, `nx ny nz` and `Confidence32` when the cloud has them, and `camera_matrix` /
/// `distortion_matrix` (zeros: the cloud carries no distortion) when it has intrinsics.
pub fn write_phoxi_ply<W: Write>(
    mut w: W,
    cloud: &Cloud,
    encoding: PlyEncoding,
) -> std::io::Result<()> {
    let n = cloud.points_cam.len();
    if cloud.width.checked_mul(cloud.height) != Some(n) {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "cloud is {} x {} but holds {n} points",
                cloud.width, cloud.height
            ),
        ));
    }
    let normals = cloud.normals_cam.as_ref().filter(|v| v.len() == n);
    let conf = cloud.confidence.as_ref().filter(|v| v.len() == n);

    let mut header = Header::new();
    header.encoding = match encoding {
        PlyEncoding::Ascii => Encoding::Ascii,
        PlyEncoding::BinaryLittleEndian => Encoding::BinaryLittleEndian,
    };
    header.comments.push(format!(
        "{PHOXI_COMMENT} ( Width = {}; Height = {})",
        cloud.width, cloud.height
    ));
    header
        .comments
        .push("units mm, written by budge-host".into());
    let mut vdef = ElementDef::new("vertex".into());
    vdef.count = n;
    for k in ["x", "y", "z"] {
        vdef.properties.add(float_prop(k));
    }
    if normals.is_some() {
        for k in ["nx", "ny", "nz"] {
            vdef.properties.add(float_prop(k));
        }
    }
    if conf.is_some() {
        vdef.properties.add(float_prop("Confidence32"));
    }
    header.elements.add(vdef.clone());

    let mut extras: Vec<(ElementDef, Record)> = Vec::new();
    if let Some(k) = cloud.intrinsics {
        let mut def = ElementDef::new("camera_matrix".into());
        def.count = 1;
        let km = [k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0];
        let mut rec = Record::default();
        for (i, v) in km.iter().enumerate() {
            def.properties.add(float_prop(&format!("cm{i}")));
            rec.values.push((format!("cm{i}"), *v));
        }
        extras.push((def, rec));
        let mut def = ElementDef::new("distortion_matrix".into());
        def.count = 1;
        let mut rec = Record::default();
        for i in 0..14 {
            def.properties.add(float_prop(&format!("dm{i}")));
            rec.values.push((format!("dm{i}"), 0.0));
        }
        extras.push((def, rec));
    }
    if cloud.height > 1 {
        let mut def = ElementDef::new("phoxi_frame_params".into());
        def.count = 1;
        let mut rec = Record::default();
        for (k, v) in [("frame_width", cloud.width), ("frame_height", cloud.height)] {
            def.properties.add(PropertyDef::new(
                k.to_owned(),
                PropertyType::Scalar(ScalarType::UInt),
            ));
            rec.values.push((k.to_owned(), v as f64));
        }
        extras.push((def, rec));
    }
    for (def, _) in &extras {
        header.elements.add(def.clone());
    }

    let mut out = std::io::BufWriter::new(&mut w);
    let vwriter = ply_rs_bw::writer::Writer::<Vertex>::new();
    vwriter.write_header(&mut out, &header)?;
    for i in 0..n {
        let p = cloud.points_cam[i].map_or([0.0; 3], |p| [p[0] * 1e3, p[1] * 1e3, p[2] * 1e3]);
        let v = Vertex {
            p,
            n: normals.map_or([0.0; 3], |v| v[i]),
            conf: conf.map_or(0.0, |c| c[i]),
        };
        match encoding {
            PlyEncoding::Ascii => vwriter.write_ascii_element(&mut out, &v, &vdef)?,
            PlyEncoding::BinaryLittleEndian => {
                vwriter.write_little_endian_element(&mut out, &v, &vdef)?
            }
        };
    }
    let rwriter = ply_rs_bw::writer::Writer::<Record>::new();
    for (def, rec) in &extras {
        match encoding {
            PlyEncoding::Ascii => rwriter.write_ascii_element(&mut out, rec, def)?,
            PlyEncoding::BinaryLittleEndian => {
                rwriter.write_little_endian_element(&mut out, rec, def)?
            }
        };
    }
    out.flush()
}

/// Writes a PhoXi-style PLY file.
pub fn write_phoxi_ply_file(
    path: &Path,
    cloud: &Cloud,
    encoding: PlyEncoding,
) -> Result<(), FileError> {
    let f = std::fs::File::create(path).map_err(|source| FileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    write_phoxi_ply(f, cloud, encoding).map_err(|source| FileError::Io {
        path: path.to_path_buf(),
        source,
    })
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

    /// The direct row decoder gives the parser's vertices bit for bit, for every scalar
    /// type in either byte order, kept and ignored fields mixed.
    #[test]
    fn binary_rows_decode_as_the_parser_reads_them() {
        let props = "property float x\nproperty uchar red\nproperty double y\nproperty short z\n\
                     property int nx\nproperty uint ny\nproperty char nz\n\
                     property float Confidence32\nproperty ushort extra\n";
        for (big, name) in [(false, "binary_little_endian"), (true, "binary_big_endian")] {
            let mut bytes =
                format!("ply\nformat {name} 1.0\nelement vertex 7\n{props}end_header\n")
                    .into_bytes();
            for i in 0..7i32 {
                let f = i as f32 * -1.37 + 0.1;
                macro_rules! put {
                    ($v:expr) => {
                        if big {
                            bytes.extend_from_slice(&$v.to_be_bytes())
                        } else {
                            bytes.extend_from_slice(&$v.to_le_bytes())
                        }
                    };
                }
                put!(f);
                put!(200u8 + i as u8);
                put!(f64::from(f) * 1e3 + 1e-9);
                put!(-300i16 * i as i16);
                put!(-7_000_001i32 * i);
                put!(4_000_000_003u32 - i as u32);
                put!(-100i8 + i as i8);
                put!(f * 0.5);
                put!(60_000u16);
            }
            let parse = |fast: bool| {
                let mut reader = Reader::new(&bytes[..]);
                let parser = Parser::<Vertex>::new();
                let header = parser.read_header(&mut reader).unwrap();
                let e = &header.elements["vertex"];
                let v = if fast {
                    read_binary_vertices(reader.get_mut(), e, header.encoding, true, true, 1.0)
                        .unwrap()
                        .unwrap()
                } else {
                    Vertices::from_parsed(
                        &parser
                            .read_payload_for_element(&mut reader, e, &header)
                            .unwrap(),
                        true,
                        true,
                        1.0,
                    )
                };
                assert!(reader.get_ref().is_empty());
                v
            };
            let (fast, slow) = (parse(true), parse(false));
            assert_eq!(fast.points.len(), 7);
            assert_eq!(vertex_bits(&fast), vertex_bits(&slow));
        }
    }

    /// Every channel's bits, a missing point as NaN bits.
    fn vertex_bits(v: &Vertices) -> Vec<u32> {
        let mut all = Vec::new();
        for p in &v.points {
            all.extend(p.unwrap_or([f32::NAN; 3]).map(f32::to_bits));
        }
        for n in v.normals.iter().flatten() {
            all.extend(n.map(f32::to_bits));
        }
        all.extend(v.conf.iter().flatten().map(|c| c.to_bits()));
        all
    }

    /// PhoXi's layout (`x y z` consecutive floats, then other fields) takes the undispatched
    /// path and reads as the parser does, zero and non-finite points missing, either order.
    #[test]
    fn consecutive_float_xyz_rows_decode_as_the_parser_reads_them() {
        let props = "property uchar red\nproperty float x\nproperty float y\nproperty float z\n\
                     property float Depth32\n";
        for (big, name) in [(false, "binary_little_endian"), (true, "binary_big_endian")] {
            let mut bytes =
                format!("ply\nformat {name} 1.0\nelement vertex 5\n{props}end_header\n")
                    .into_bytes();
            let rows: [[f32; 3]; 5] = [
                [1.5, -2.25, 900.125],
                [0.0, 0.0, 0.0],
                [f32::NAN, 1.0, 2.0],
                [-0.0, 0.0, 0.0],
                [3.0e-3, f32::INFINITY, 1.0],
            ];
            for (i, r) in rows.iter().enumerate() {
                bytes.push(i as u8);
                for v in r.iter().chain(&[7.5f32]) {
                    if big {
                        bytes.extend_from_slice(&v.to_be_bytes());
                    } else {
                        bytes.extend_from_slice(&v.to_le_bytes());
                    }
                }
            }
            let mut reader = Reader::new(&bytes[..]);
            let parser = Parser::<Vertex>::new();
            let header = parser.read_header(&mut reader).unwrap();
            let e = &header.elements["vertex"];
            let mut payload = *reader.get_ref();
            let fast = read_binary_vertices(&mut payload, e, header.encoding, false, false, 1e-3)
                .unwrap()
                .unwrap();
            assert!(payload.is_empty());
            let slow = Vertices::from_parsed(
                &parser
                    .read_payload_for_element(&mut reader, e, &header)
                    .unwrap(),
                false,
                false,
                1e-3,
            );
            assert_eq!(vertex_bits(&fast), vertex_bits(&slow));
            let valid: Vec<bool> = fast.points.iter().map(Option::is_some).collect();
            assert_eq!(valid, [true, false, false, false, false]);
        }
    }
}
