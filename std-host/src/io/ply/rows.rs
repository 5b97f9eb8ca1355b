//! A PLY file's vertex rows decoded into the cloud's channels: through the parser's
//! per-property access ([`Vertex`]) for ASCII and list-bearing files, straight from the
//! bytes for binary rows of scalars ([`read_binary_vertices`]).

use std::io::{BufRead, Read};

use ply_rs_bw::ply::{
    ElementDef, Encoding, PropertyAccess, PropertyAccessResult, PropertyType, ScalarType,
};

use super::ply_err;
use crate::io::{to_metres, ReadError};

#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Vertex {
    pub(super) p: [f32; 3],
    pub(super) n: [f32; 3],
    pub(super) conf: f32,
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

pub(super) fn scalar_size(t: &ScalarType) -> u64 {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

/// Bytes one record of a scalar-only element takes in binary; `None` if it has lists.
pub(super) fn binary_stride(e: &ElementDef) -> Option<u64> {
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
pub(super) enum Slot {
    P(usize),
    N(usize),
    Conf,
}

pub(super) fn slot(key: &str) -> Option<Slot> {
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
pub(super) fn scalar_f32(t: &ScalarType, b: &[u8], big_endian: bool) -> f32 {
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
pub(super) struct Vertices {
    pub(super) points: Vec<Option<[f32; 3]>>,
    pub(super) normals: Option<Vec<[f32; 3]>>,
    pub(super) conf: Option<Vec<f32>>,
    /// Metres per file unit already applied to `points` (1 while the units are unknown).
    pub(super) scale: f32,
}

/// A point from its coordinates' bits, scaled: missing when one is not finite or all three
/// are zero (PhoXi's no-return), as [`to_metres`] decides.
pub(super) fn point_from_bits(bits: [u32; 3], scale: f32) -> Option<[f32; 3]> {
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
    pub(super) fn with_capacity(n: usize, normals: bool, conf: bool) -> Self {
        Self {
            points: Vec::with_capacity(n),
            normals: normals.then(|| Vec::with_capacity(n)),
            conf: conf.then(|| Vec::with_capacity(n)),
            scale: 1.0,
        }
    }

    pub(super) fn push(&mut self, v: &Vertex) {
        self.points.push(to_metres(v.p, self.scale));
        if let Some(n) = &mut self.normals {
            n.push(v.n);
        }
        if let Some(c) = &mut self.conf {
            c.push(v.conf);
        }
    }

    pub(super) fn from_parsed(parsed: &[Vertex], normals: bool, conf: bool, scale: f32) -> Self {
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
pub(super) struct Counted<R> {
    pub(super) inner: R,
    pub(super) consumed: u64,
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
pub(super) const BLOCK_ROWS: usize = 8192;

/// The vertex rows of a binary PLY whose vertex properties are all scalars (every PhoXi,
/// PCL and Open3D export), decoded straight from the bytes: the same values as the
/// parser's per-property reads at a fraction of their cost, since a row is fixed-size and
/// only the fields kept are touched; `x y z` as three consecutive floats (PhoXi's layout)
/// are read without any per-field dispatch. Reads the rows from `input` a block at a time;
/// `Ok(None)` (nothing read) for ASCII or lists, left to the parser.
#[allow(clippy::cast_possible_truncation)] // a scalar is at most 8 bytes
pub(super) fn read_binary_vertices<R: Read>(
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
pub(super) fn decode_rows(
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

#[cfg(test)]
mod tests {
    use ply_rs_bw::parser::{Parser, Reader};

    use super::*;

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
