//! Any bytes as a scene file: parse, validate, build the controller; never panic.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Err(e) = nhsim_scenes::fuzzing::exercise(data) {
        panic!("{e}");
    }
});
