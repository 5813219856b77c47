//! The Stylos `config.json` resolver: the file's fields, resolved against the released model's
//! tensor shapes.
#![no_main]
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use stylos_model::stylos::config::Shapes;
use stylos_model::stylos::{ConfigOnly, StylosConfig, schema};

fn released() -> &'static Shapes {
    static SHAPES: OnceLock<Shapes> = OnceLock::new();
    SHAPES.get_or_init(|| {
        schema(&StylosConfig::released())
            .into_iter()
            .map(|(k, (shape, _))| (k, shape))
            .collect()
    })
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(only) = ConfigOnly::from_json(text)
        && let Ok(cfg) = StylosConfig::resolve(released(), &only)
    {
        let _ = cfg.flops(2, 56, 56);
    }
});
