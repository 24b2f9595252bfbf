//! The model file parser on arbitrary text. Property: a model or an error, never a panic; a
//! model that converts to plant parameters converts to valid ones.
#![no_main]

use libfuzzer_sys::fuzz_target;
use twinworm_lab::model::IdentifiedModel;
use twinworm_plant::Params;

fuzz_target!(|bytes: &[u8]| {
    let Ok(text) = core::str::from_utf8(bytes) else {
        return;
    };
    let Ok(model) = IdentifiedModel::from_toml_str(text) else {
        return;
    };
    let _ = model.validate();
    if let Ok(params) = model.to_params(&Params::default()) {
        assert!(params.validate().is_ok(), "{text}");
    }
    let _ = model.to_toml_string();
});
