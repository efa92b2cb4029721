//! Arbitrary bytes through the scene-file parser; a scene it accepts must
//! render and write back to itself.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| spherecast_tests::fuzz::scene_file(data));
