//! PhoXi-style PLY files written from a cloud (tests and tools make reference scans).

use std::io::Write;
use std::path::Path;

use ply_rs_bw::ply::{
    Addable, ElementDef, Encoding, Header, PropertyDef, PropertyType, ScalarType,
};

use super::rows::Vertex;
use super::{PlyEncoding, Record, PHOXI_COMMENT};
use crate::cloud::Cloud;
use crate::io::FileError;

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
