//! Writes a synthetic PhoXi-like scan of ten boxes in a bin, with the bin, extrinsics and
//! intrinsics files `budge plan --cloud` needs, and the object points as PCD for comparing
//! with PCL's `pcl_cluster_extraction`.
//!
//! `cargo run --release -p budge-host --example synthetic_scan -- OUT_DIR [SCALE] [SEED]
//! [NOISE_M DROPOUT]` (SCALE 1: 1032 x 772, 2: 2064 x 1544). NOISE_M adds isotropic sensor
//! noise, uniform in +-NOISE_M metres on each camera axis, on top of the frame's 0.2 mm
//! depth noise; DROPOUT is the fraction of valid pixels turned into missing ones (the
//! issue's frames: `0.0003 0.01`).

use std::io::BufWriter;
use std::path::PathBuf;

use budge_host::cloud::Cloud;
use budge_host::frame::to_bin_frame;
use budge_host::io::pcd::{write_pcd, PcdEncoding};
use budge_host::io::ply::{write_phoxi_ply_file, PlyEncoding};
use budge_host::io::tiff::write_depth_tiff_file;
use budge_host::segment::{crop, remove_floor, SegmentParams};
use budge_host::synthetic::phoxi_like;
use rand_core::{RngCore, SeedableRng};

/// A uniform draw in [0, 1).
#[allow(clippy::cast_precision_loss)]
fn unit(rng: &mut impl RngCore) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// Isotropic noise and dropouts over the valid points, deterministic in `seed`.
#[allow(clippy::cast_possible_truncation)]
fn degrade(cloud: &mut Cloud, noise: f64, dropout: f64, seed: u64) {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed ^ 0x5eed_d20b);
    for p in cloud.points_cam.iter_mut() {
        let Some(q) = p else { continue };
        if unit(&mut rng) < dropout {
            *p = None;
            continue;
        }
        for c in q.iter_mut() {
            *c += (noise * (unit(&mut rng) * 2.0 - 1.0)) as f32;
        }
    }
}

fn main() -> Result<(), Box<dyn core::error::Error>> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(
        args.next()
            .ok_or("usage: synthetic_scan OUT_DIR [SCALE] [SEED]")?,
    );
    let scale: usize = args.next().map_or(Ok(1), |s| s.parse())?;
    let seed: u64 = args.next().map_or(Ok(0), |s| s.parse())?;
    let noise: f64 = args.next().map_or(Ok(0.0), |s| s.parse())?;
    let dropout: f64 = args.next().map_or(Ok(0.0), |s| s.parse())?;
    std::fs::create_dir_all(&dir)?;
    let mut s = phoxi_like(scale, seed);
    if noise > 0.0 || dropout > 0.0 {
        degrade(&mut s.cloud, noise, dropout, seed);
    }
    write_phoxi_ply_file(
        &dir.join("scan.ply"),
        &s.cloud,
        PlyEncoding::BinaryLittleEndian,
    )?;
    write_depth_tiff_file(&dir.join("depth.tif"), &s.cloud)?;
    let b = s.bin;
    std::fs::write(
        dir.join("bin.toml"),
        format!(
            "version = 1\n[bin]\nmin = {:?}\nmax = {:?}\nwall_height = {}\n",
            b.min, b.max, b.wall_height
        ),
    )?;
    std::fs::write(
        dir.join("extrinsics.toml"),
        format!("version = 1\nmatrix = {:?}\n", s.camera_to_bin.matrix),
    )?;
    let k = s.cloud.intrinsics.ok_or("no intrinsics")?;
    std::fs::write(
        dir.join("intrinsics.toml"),
        format!(
            "version = 1\nfx = {}\nfy = {}\ncx = {}\ncy = {}\n",
            k.fx, k.fy, k.cx, k.cy
        ),
    )?;
    // The object points the clustering step sees (bin frame), as an unorganised PCD.
    let params = SegmentParams::default();
    let mut pts = to_bin_frame(&s.cloud, &s.camera_to_bin);
    crop(&mut pts, &b, &params);
    remove_floor(&mut pts, &params);
    let objects = Cloud {
        width: pts.len(),
        height: 1,
        points_cam: pts.points_bin.iter().map(|p| Some(*p)).collect(),
        ..Cloud::default()
    };
    let f = std::fs::File::create(dir.join("objects.pcd"))?;
    write_pcd(BufWriter::new(f), &objects, PcdEncoding::Binary)?;
    println!(
        "{}: {} x {} scan, {} object points",
        dir.display(),
        s.cloud.width,
        s.cloud.height,
        pts.len()
    );
    Ok(())
}
