//! Any bytes as f64 inputs to Hertz, the traction law and the limits: never panic, never NaN
//! from valid inputs.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Err(e) = nhsim_contact::fuzzing::exercise(data) {
        panic!("{e}");
    }
});
