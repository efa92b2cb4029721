//! A frame of more spheres than a `u16` can index must not compile: the
//! SIMD kernel's bins store sphere indices as `u16`, and the capacity `N`
//! is checked when `Frame::<N>::new` is instantiated (here by taking it
//! as a function pointer; it is never called).

use spherecast_core::{Error, Frame, HitMode, Scene};

const N: usize = (1 << 16) + 1;

fn main() {
    let prepare: fn(&Scene<N>, HitMode) -> Result<Frame<N>, Error> = Frame::new;
    std::hint::black_box(prepare);
}
