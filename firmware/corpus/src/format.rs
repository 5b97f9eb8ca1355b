//! The corpus file, format version 1: little-endian, no padding, read without allocating.
//!
//! ```text
//! header   magic "BUDGECRP" (8 bytes), u16 version = 1, u16 reserved = 0, u32 scene count
//! scene    u32 kind, u64 seed,
//!          f32 bin min x, min y, max x, max y, wall height        (bin frame, metres)
//!          f32 pusher width, thickness, height                    (metres)
//!          u32 cluster count (at most MAX_CLUSTERS), then each cluster:
//! cluster  u32 point count (at most MAX_POINTS), then x, y, z f32 per point (bin frame, m)
//! ```
//!
//! Floats are stored as raw bits, so NaN, infinities and huge values survive the round trip.

use budge::{Bin, Pusher};

use crate::{Kind, MAX_CLUSTERS, MAX_POINTS};

/// First eight bytes of every corpus file.
pub const MAGIC: [u8; 8] = *b"BUDGECRP";
/// The only format version this reader knows.
pub const VERSION: u16 = 1;
/// Bytes before the first scene.
pub const HEADER_LEN: usize = 16;

/// Why corpus bytes were refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum CorpusError {
    /// The file does not start with [`MAGIC`].
    BadMagic,
    /// The file's version is not [`VERSION`].
    UnsupportedVersion(u16),
    /// The bytes end inside a record; the offset where more were needed.
    Truncated {
        /// Byte offset of the incomplete field.
        offset: usize,
    },
    /// A scene kind tag this reader does not know.
    UnknownKind(u32),
    /// A scene with more than [`MAX_CLUSTERS`] clusters.
    TooManyClusters(u32),
    /// A cluster with more than [`MAX_POINTS`] points.
    TooManyPoints(u32),
    /// Bytes left after the last scene the header announced.
    TrailingBytes {
        /// Byte offset of the first extra byte.
        offset: usize,
    },
}

impl core::fmt::Display for CorpusError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            Self::BadMagic => f.write_str("not a budge corpus (bad magic)"),
            Self::UnsupportedVersion(v) => write!(f, "unsupported corpus version {v}"),
            Self::Truncated { offset } => write!(f, "corpus truncated at byte {offset}"),
            Self::UnknownKind(k) => write!(f, "unknown scene kind {k}"),
            Self::TooManyClusters(n) => {
                write!(f, "scene has {n} clusters, more than {MAX_CLUSTERS}")
            }
            Self::TooManyPoints(n) => write!(f, "cluster has {n} points, more than {MAX_POINTS}"),
            Self::TrailingBytes { offset } => write!(f, "unexpected bytes at offset {offset}"),
        }
    }
}

impl core::error::Error for CorpusError {}

/// A little-endian cursor that never panics: every read checks the remaining length.
#[derive(Clone, Debug)]
struct Reader<'a> {
    bytes: &'a [u8],
    offset: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], CorpusError> {
        let truncated = CorpusError::Truncated {
            offset: self.offset,
        };
        let rest = self.bytes.get(self.offset..).ok_or(truncated)?;
        let head = rest.get(..n).ok_or(truncated)?;
        self.offset += n;
        Ok(head)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], CorpusError> {
        let mut out = [0u8; N];
        out.copy_from_slice(self.take(N)?);
        Ok(out)
    }

    fn u16(&mut self) -> Result<u16, CorpusError> {
        self.array().map(u16::from_le_bytes)
    }

    fn u32(&mut self) -> Result<u32, CorpusError> {
        self.array().map(u32::from_le_bytes)
    }

    fn u64(&mut self) -> Result<u64, CorpusError> {
        self.array().map(u64::from_le_bytes)
    }

    fn f32(&mut self) -> Result<f32, CorpusError> {
        self.array().map(f32::from_le_bytes)
    }
}

/// A parsed corpus: the header is checked, scenes are decoded lazily by [`Corpus::scenes`].
#[derive(Clone, Copy, Debug)]
pub struct Corpus<'a> {
    bytes: &'a [u8],
    count: u32,
}

impl<'a> Corpus<'a> {
    /// Checks magic and version.
    pub fn parse(bytes: &'a [u8]) -> Result<Self, CorpusError> {
        let mut r = Reader { bytes, offset: 0 };
        if r.array::<8>()? != MAGIC {
            return Err(CorpusError::BadMagic);
        }
        let version = r.u16()?;
        if version != VERSION {
            return Err(CorpusError::UnsupportedVersion(version));
        }
        let _reserved = r.u16()?;
        let count = r.u32()?;
        Ok(Self { bytes, count })
    }

    /// Number of scenes the header announces.
    pub fn len(&self) -> u32 {
        self.count
    }

    /// True when the header announces no scene.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The scenes in file order; after the last one, any trailing byte is an error. Each
    /// item costs one pass over that scene's bytes.
    pub fn scenes(&self) -> Scenes<'a> {
        Scenes {
            reader: Reader {
                bytes: self.bytes,
                offset: HEADER_LEN,
            },
            left: self.count,
            failed: false,
        }
    }
}

/// Iterator over a corpus's scenes; stops after the first error.
#[derive(Clone, Debug)]
pub struct Scenes<'a> {
    reader: Reader<'a>,
    left: u32,
    failed: bool,
}

impl<'a> Iterator for Scenes<'a> {
    type Item = Result<SceneRecord<'a>, CorpusError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed {
            return None;
        }
        if self.left == 0 {
            self.failed = true;
            let offset = self.reader.offset;
            return (offset != self.reader.bytes.len())
                .then_some(Err(CorpusError::TrailingBytes { offset }));
        }
        self.left -= 1;
        let item = SceneRecord::read(&mut self.reader);
        self.failed = item.is_err();
        Some(item)
    }
}

/// One scene as stored: bin, pusher, seed and the clusters' raw bytes (checked for length).
#[derive(Clone, Copy, Debug)]
pub struct SceneRecord<'a> {
    /// What the scene exercises.
    pub kind: Kind,
    /// Seed handed to the planner (the quasi-random policy draws from it).
    pub seed: u64,
    /// The bin as stored (may be invalid on purpose).
    pub bin: Bin,
    /// The pusher as stored (may be invalid on purpose).
    pub pusher: Pusher,
    cluster_count: u32,
    clusters: &'a [u8],
}

impl<'a> SceneRecord<'a> {
    fn read(r: &mut Reader<'a>) -> Result<Self, CorpusError> {
        let tag = r.u32()?;
        let kind = Kind::from_tag(tag).ok_or(CorpusError::UnknownKind(tag))?;
        let seed = r.u64()?;
        let bin = Bin {
            min: [r.f32()?, r.f32()?],
            max: [r.f32()?, r.f32()?],
            wall_height: r.f32()?,
        };
        let pusher = Pusher {
            width: r.f32()?,
            thickness: r.f32()?,
            height: r.f32()?,
        };
        let cluster_count = r.u32()?;
        if cluster_count as usize > MAX_CLUSTERS {
            return Err(CorpusError::TooManyClusters(cluster_count));
        }
        let start = r.offset;
        for _ in 0..cluster_count {
            let points = r.u32()?;
            if points as usize > MAX_POINTS {
                return Err(CorpusError::TooManyPoints(points));
            }
            r.take(points as usize * 12)?;
        }
        let clusters = r
            .bytes
            .get(start..r.offset)
            .ok_or(CorpusError::Truncated { offset: start })?;
        Ok(Self {
            kind,
            seed,
            bin,
            pusher,
            cluster_count,
            clusters,
        })
    }

    /// Number of clusters stored.
    pub fn cluster_count(&self) -> u32 {
        self.cluster_count
    }

    /// The clusters in file order (lengths were checked when the scene was read).
    pub fn clusters(&self) -> Clusters<'a> {
        Clusters {
            reader: Reader {
                bytes: self.clusters,
                offset: 0,
            },
        }
    }
}

/// Iterator over a scene's clusters.
#[derive(Clone, Debug)]
pub struct Clusters<'a> {
    reader: Reader<'a>,
}

impl<'a> Iterator for Clusters<'a> {
    type Item = ClusterRecord<'a>;

    fn next(&mut self) -> Option<Self::Item> {
        let count = self.reader.u32().ok()?;
        let bytes = self.reader.take(count as usize * 12).ok()?;
        Some(ClusterRecord { bytes })
    }
}

/// One cluster's stored points.
#[derive(Clone, Copy, Debug)]
pub struct ClusterRecord<'a> {
    bytes: &'a [u8],
}

impl ClusterRecord<'_> {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.bytes.len() / 12
    }

    /// True for a cluster without points.
    pub fn is_empty(&self) -> bool {
        self.bytes.is_empty()
    }

    /// Decodes the points into `buf` (bin frame, metres) and returns the filled part; at most
    /// `buf.len()` points are decoded.
    pub fn decode<'b>(&self, buf: &'b mut [[f32; 3]]) -> &'b [[f32; 3]] {
        let mut n = 0;
        for (slot, raw) in buf.iter_mut().zip(self.bytes.chunks_exact(12)) {
            let mut r = Reader {
                bytes: raw,
                offset: 0,
            };
            // chunks_exact(12) guarantees the three reads succeed.
            *slot = [
                r.f32().unwrap_or(f32::NAN),
                r.f32().unwrap_or(f32::NAN),
                r.f32().unwrap_or(f32::NAN),
            ];
            n += 1;
        }
        let filled: &'b [[f32; 3]] = buf;
        filled.get(..n).unwrap_or(&[])
    }
}

/// Writes corpus bytes: the encoder the generator uses, kept next to the reader.
#[derive(Debug)]
pub struct Writer<F: FnMut(&[u8])> {
    out: F,
}

impl<F: FnMut(&[u8])> Writer<F> {
    /// Starts a corpus of `scenes` scenes, writing the header.
    pub fn new(mut out: F, scenes: u32) -> Self {
        out(&MAGIC);
        out(&VERSION.to_le_bytes());
        out(&0u16.to_le_bytes());
        out(&scenes.to_le_bytes());
        Self { out }
    }

    /// Writes one scene; `clusters` are point lists in the bin frame (metres).
    pub fn scene(
        &mut self,
        kind: Kind,
        seed: u64,
        bin: &Bin,
        pusher: &Pusher,
        clusters: &[&[[f32; 3]]],
    ) {
        let out = &mut self.out;
        out(&(kind as u32).to_le_bytes());
        out(&seed.to_le_bytes());
        for v in [
            bin.min[0],
            bin.min[1],
            bin.max[0],
            bin.max[1],
            bin.wall_height,
        ] {
            out(&v.to_le_bytes());
        }
        for v in [pusher.width, pusher.thickness, pusher.height] {
            out(&v.to_le_bytes());
        }
        out(&(clusters.len() as u32).to_le_bytes());
        for c in clusters {
            out(&(c.len() as u32).to_le_bytes());
            for p in c.iter() {
                for v in p {
                    out(&v.to_le_bytes());
                }
            }
        }
    }
}
