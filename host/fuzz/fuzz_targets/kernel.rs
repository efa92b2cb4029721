//! Arbitrary numbers (NaN, infinities and subnormals included) through
//! `Scene::push` and `Frame::new`; a scene that passes must render.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| spherecast_tests::fuzz::kernel(data));
