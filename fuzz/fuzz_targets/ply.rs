//! PLY reader (PhoXi organised and plain, ASCII and binary) over arbitrary bytes: a cloud or a
//! typed error, never a panic; a cloud keeps the invariants `Cloud` documents.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(cloud) = budge_host::io::ply::read_ply(data) {
        budge_fuzz::check_cloud(&cloud);
    }
});
