//! The largest capacity the bins can index, `1 << 16`, compiles (the
//! boundary next to `capacity_above_u16.rs`).

use spherecast_core::{Error, Frame, HitMode, Scene};

const N: usize = 1 << 16;

fn main() {
    let prepare: fn(&Scene<N>, HitMode) -> Result<Frame<N>, Error> = Frame::new;
    std::hint::black_box(prepare);
}
