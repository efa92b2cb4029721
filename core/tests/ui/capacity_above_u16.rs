//! Indices are `u32` now: a frame of more spheres than a `u16` can index
//! compiles (the old `1 << 16` cap is gone).

use spherecast_core::{Error, Frame, HitMode, Scene};

const N: usize = (1 << 16) + 1;

fn main() {
    let prepare: fn(&Scene<N>, HitMode) -> Result<Frame<N>, Error> = Frame::new;
    std::hint::black_box(prepare);
}
