//! The weights loader: a safetensors file in memory, then every tensor read as f32 (and as i8
//! with a scale, the quantized layout).
#![no_main]
use libfuzzer_sys::fuzz_target;
use stylos_nn::weights::WeightFile;

fuzz_target!(|data: &[u8]| {
    let Ok(file) = WeightFile::from_bytes("fuzz.safetensors", data.to_vec()) else {
        return;
    };
    for name in file.names() {
        let _ = file.info(&name);
        let _ = file.f32(&name, None);
        let _ = file.i32(&name);
    }
});
