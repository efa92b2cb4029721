//! An inline frame's storage is inferred from its scene: a `Frame<4>`
//! cannot be prepared from a `Scene<8>` (it could not hold its spheres).

use spherecast_core::{Error, Frame, HitMode, Scene};

fn main() {
    let prepare: fn(&Scene<8>, HitMode) -> Result<Frame<4>, Error> = Frame::new;
    std::hint::black_box(prepare);
}
