//! A Stylos checkpoint folder: `model.safetensors` (header and tensor table) and `config.json`,
//! opened as `render --model` opens it (`CheckpointInfo::open`), and the table on its own.
#![no_main]
use std::path::Path;

use libfuzzer_sys::fuzz_target;
use stylos_model::stylos::{CheckpointInfo, StylosConfig, TensorTable};

fuzz_target!(|data: &[u8]| {
    let [weights, config] = stylos_fuzz::parts(data, 2)[..] else {
        unreachable!()
    };
    // The table straight from a header, with the data section as long as the input says.
    if weights.len() >= 8 {
        let data_len = u64::from_le_bytes(weights[..8].try_into().unwrap());
        if let Ok(table) = TensorTable::from_header(Path::new("fuzz"), &weights[8..], data_len) {
            let _ = StylosConfig::resolve(&table.shapes(), &Default::default());
        }
    }
    let dir = stylos_fuzz::scratch("checkpoint");
    stylos_fuzz::put(&dir, "model.safetensors", weights);
    if !config.is_empty() {
        stylos_fuzz::put(&dir, "config.json", config);
    }
    let _ = CheckpointInfo::open(&dir);
});
