//! Writes a synthetic PhoXi-like scan of ten boxes in a bin, with the bin, extrinsics and
//! intrinsics files `budge plan --cloud` needs, and the object points as PCD for comparing
//! with PCL's `pcl_cluster_extraction`.
//!
//! `cargo run --release -p budge-host --example synthetic_scan -- OUT_DIR [SCALE] [SEED]`
//! (SCALE 1: 1032 x 772, 2: 2064 x 1544).

use std::io::BufWriter;
use std::path::PathBuf;

use budge_host::cloud::Cloud;
use budge_host::frame::to_bin_frame;
use budge_host::io::pcd::{write_pcd, PcdEncoding};
use budge_host::io::ply::{write_phoxi_ply_file, PlyEncoding};
use budge_host::io::tiff::write_depth_tiff_file;
use budge_host::segment::{crop, remove_floor, SegmentParams};
use budge_host::synthetic::phoxi_like;

fn main() -> Result<(), Box<dyn core::error::Error>> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(
        args.next()
            .ok_or("usage: synthetic_scan OUT_DIR [SCALE] [SEED]")?,
    );
    let scale: usize = args.next().map_or(Ok(1), |s| s.parse())?;
    let seed: u64 = args.next().map_or(Ok(0), |s| s.parse())?;
    std::fs::create_dir_all(&dir)?;
    let s = phoxi_like(scale, seed);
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
