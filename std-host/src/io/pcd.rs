//! PCD (PCL's format): ascii, binary and binary_compressed, through the maintained `pcd-rs`
//! crate. Organised clouds (HEIGHT > 1) keep their raster with NaN points as missing; the
//! host checks sizes in the header against the data before `pcd-rs` reads it, so a header
//! that lies gets a sentence instead of a huge allocation.

use std::io::{Read, Seek, Write};
use std::path::Path;

use pcd_rs::{DataKind, DynReader, DynRecord, DynWriter, Field, PcdMeta, ValueKind, WriterInit};

use super::{at, compact_unorganised, read_bytes, to_metres, FileError, ReadError, Units};
use crate::cloud::Cloud;

/// Most scalar values per point the reader accepts (PCL clouds carry a handful).
const MAX_VALUES_PER_POINT: u64 = 4096;
/// LZF expands at most ~132x (a 2-byte back reference yields 264 bytes); a larger declared
/// uncompressed size is a lie.
const MAX_LZF_RATIO: u64 = 140;

fn pcd_err(e: impl core::fmt::Display) -> ReadError {
    ReadError::Pcd(e.to_string().replace(['\n', '\t'], " "))
}

fn field_value(f: &Field) -> Option<f32> {
    #[allow(clippy::cast_possible_truncation, clippy::cast_precision_loss)]
    match f {
        Field::F32(v) => v.first().copied(),
        Field::F64(v) => v.first().map(|x| *x as f32),
        Field::I8(v) => v.first().map(|x| f32::from(*x)),
        Field::U8(v) => v.first().map(|x| f32::from(*x)),
        Field::I16(v) => v.first().map(|x| f32::from(*x)),
        Field::U16(v) => v.first().map(|x| f32::from(*x)),
        Field::I32(v) => v.first().map(|x| *x as f32),
        Field::U32(v) => v.first().map(|x| *x as f32),
        Field::I64(v) => v.first().map(|x| *x as f32),
        Field::U64(v) => v.first().map(|x| *x as f32),
    }
}

/// Reads a PCD cloud from bytes, guessing units (see [`Units::Auto`]).
pub fn read_pcd(bytes: &[u8]) -> Result<Cloud, ReadError> {
    read_pcd_with_units(bytes, Units::Auto)
}

/// Reads a PCD cloud from bytes with the given units; metres out, camera frame.
pub fn read_pcd_with_units(bytes: &[u8], units: Units) -> Result<Cloud, ReadError> {
    let mut rest: &[u8] = bytes;
    let meta = PcdMeta::from_reader(&mut rest).map_err(pcd_err)?;
    let mut values_per_point: u64 = 0;
    let mut record_size: u64 = 0;
    for f in meta.field_defs.iter() {
        values_per_point = values_per_point.saturating_add(f.count);
        record_size =
            record_size.saturating_add((f.kind.byte_size() as u64).saturating_mul(f.count));
    }
    if values_per_point > MAX_VALUES_PER_POINT {
        return Err(ReadError::Unsupported(format!(
            "{values_per_point} values per point (at most {MAX_VALUES_PER_POINT})"
        )));
    }
    let declared = meta.num_points.saturating_mul(record_size);
    let available = rest.len() as u64;
    match meta.data {
        DataKind::Ascii => {
            // One line per point: at least two bytes each.
            if meta.num_points.saturating_mul(2) > available.saturating_add(1) {
                return Err(ReadError::Truncated {
                    what: format!("{} ascii points", meta.num_points),
                    declared: meta.num_points.saturating_mul(2),
                    available,
                });
            }
        }
        DataKind::Binary => {
            if declared > available {
                return Err(ReadError::Truncated {
                    what: format!("{} points of {record_size} bytes", meta.num_points),
                    declared,
                    available,
                });
            }
        }
        DataKind::BinaryCompressed => {
            let mut sizes = [0u8; 8];
            let mut r = rest;
            r.read_exact(&mut sizes).map_err(|_| ReadError::Truncated {
                what: "compressed block sizes".into(),
                declared: 8,
                available,
            })?;
            let compressed =
                u64::from(u32::from_le_bytes([sizes[0], sizes[1], sizes[2], sizes[3]]));
            let uncompressed =
                u64::from(u32::from_le_bytes([sizes[4], sizes[5], sizes[6], sizes[7]]));
            if compressed > available - 8 {
                return Err(ReadError::Truncated {
                    what: "compressed point data".into(),
                    declared: compressed,
                    available: available - 8,
                });
            }
            if uncompressed != declared {
                return Err(ReadError::Invalid(format!(
                    "the compressed block unpacks to {uncompressed} bytes but {} points of {record_size} bytes need {declared}",
                    meta.num_points
                )));
            }
            if uncompressed > compressed.saturating_mul(MAX_LZF_RATIO).saturating_add(64) {
                return Err(ReadError::Invalid(format!(
                    "{compressed} compressed bytes cannot unpack to {uncompressed}"
                )));
            }
        }
    }

    let index_of = |name: &str| meta.field_defs.iter().position(|f| f.name == name);
    let missing = |name: &str| ReadError::Missing(format!("the PCD field `{name}`"));
    let ix = index_of("x").ok_or_else(|| missing("x"))?;
    let iy = index_of("y").ok_or_else(|| missing("y"))?;
    let iz = index_of("z").ok_or_else(|| missing("z"))?;
    let normals = match (
        index_of("normal_x"),
        index_of("normal_y"),
        index_of("normal_z"),
    ) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        _ => None,
    };

    let reader = DynReader::from_bytes(bytes).map_err(pcd_err)?;
    // Bounded by the size checks above (no collect: pcd-rs' size_hint trusts the header).
    let n = usize::try_from(meta.num_points)
        .map_err(|_| ReadError::Invalid("too many points".into()))?;
    let mut raw: Vec<[f32; 3]> = Vec::with_capacity(n.min(bytes.len()));
    let mut raw_n: Vec<[f32; 3]> = Vec::new();
    for rec in reader {
        let DynRecord(fields) = rec.map_err(pcd_err)?;
        let get = |i: usize| fields.get(i).and_then(field_value).unwrap_or(f32::NAN);
        raw.push([get(ix), get(iy), get(iz)]);
        if let Some([a, b, c]) = normals {
            raw_n.push([get(a), get(b), get(c)]);
        }
    }
    if raw.len() != n {
        return Err(ReadError::Truncated {
            what: format!("{n} points"),
            declared: meta.num_points,
            available: raw.len() as u64,
        });
    }
    let (width, height) = match (usize::try_from(meta.width), usize::try_from(meta.height)) {
        (Ok(w), Ok(h)) if h > 1 && w.checked_mul(h) == Some(n) => (w, h),
        _ => (n, 1),
    };
    let scale = units.scale_for(
        raw.iter()
            .copied()
            .filter(|p| p.iter().all(|v| v.is_finite())),
    );
    let points_cam = raw.iter().map(|p| to_metres(*p, scale)).collect();
    let mut cloud = Cloud {
        width,
        height,
        points_cam,
        normals_cam: normals.map(|_| raw_n),
        confidence: None,
        intrinsics: None,
    };
    compact_unorganised(&mut cloud);
    if cloud.valid_count() == 0 {
        return Err(ReadError::Empty);
    }
    Ok(cloud)
}

/// Reads a PCD file, naming it in the error.
pub fn read_pcd_file(path: &Path, units: Units) -> Result<Cloud, FileError> {
    let bytes = read_bytes(path)?;
    read_pcd_with_units(&bytes, units).map_err(at(path))
}

/// PCD data section encodings for the writer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PcdEncoding {
    /// `DATA ascii`.
    Ascii,
    /// `DATA binary`.
    Binary,
    /// `DATA binary_compressed` (LZF).
    BinaryCompressed,
}

/// Writes a cloud as PCD with fields x y z (metres, F32); missing pixels of an organised
/// cloud are NaN as PCL writes them.
pub fn write_pcd<W: Write + Seek>(w: W, cloud: &Cloud, enc: PcdEncoding) -> std::io::Result<()> {
    let other = |e: pcd_rs::Error| std::io::Error::other(e.to_string());
    let schema = pcd_rs::Schema::from_iter([
        ("x", ValueKind::F32, 1),
        ("y", ValueKind::F32, 1),
        ("z", ValueKind::F32, 1),
    ]);
    let mut writer: DynWriter<W> = WriterInit {
        width: cloud.width as u64,
        height: cloud.height as u64,
        viewpoint: Default::default(),
        data_kind: match enc {
            PcdEncoding::Ascii => DataKind::Ascii,
            PcdEncoding::Binary => DataKind::Binary,
            PcdEncoding::BinaryCompressed => DataKind::BinaryCompressed,
        },
        schema: Some(schema),
        version: None,
    }
    .build_from_writer(w)
    .map_err(other)?;
    for p in &cloud.points_cam {
        let p = p.unwrap_or([f32::NAN; 3]);
        writer
            .push(&DynRecord(vec![
                Field::F32(vec![p[0]]),
                Field::F32(vec![p[1]]),
                Field::F32(vec![p[2]]),
            ]))
            .map_err(other)?;
    }
    writer.finish().map_err(other)
}
