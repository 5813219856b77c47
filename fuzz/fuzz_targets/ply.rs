//! 3DGS PLY: ascii, binary little and big endian, with both policies for non-finite values.
#![no_main]
use libfuzzer_sys::fuzz_target;
use stylos_splat::ply::{NonFinitePolicy, ReadOptions, read_ply_bytes};

fuzz_target!(|data: &[u8]| {
    for non_finite in [NonFinitePolicy::Reject, NonFinitePolicy::Drop] {
        let options = ReadOptions { non_finite };
        if let Ok(scene) = read_ply_bytes(data, "fuzz.ply", &options) {
            // What reads must also write (every value finite).
            let _ = stylos_splat::ply::encode_ply(&scene);
        }
    }
});
