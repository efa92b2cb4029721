//! A stand-in for a display driver: it accepts what embedded-graphics
//! sends and keeps only a checksum, so the firmware can check that
//! `draw_frame` delivered exactly the pixels of a direct render.

use core::convert::Infallible;

use embedded_graphics_core::Pixel;
use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::{OriginDimensions, Point, Size};
use embedded_graphics_core::pixelcolor::{Rgb888, RgbColor};
use embedded_graphics_core::primitives::Rectangle;

use spherecast_firmware::scenes::Fnv1a;

/// A `width` x `height` display that checksums the pixels it is sent, in
/// the order sent, and checks that they arrive as whole rows, top down, and
/// grey (the three channels equal: the scenes are grey). The checksum is of
/// one channel, so that it equals that of the 8-bit grey render.
pub struct ChecksumDisplay {
    size: Size,
    sum: Fnv1a,
    /// The next row expected; `height` once the frame is complete.
    next_row: u32,
    calls: u32,
    /// Set when something arrived that a row-streaming driver would not
    /// expect: a single-pixel write, or a row out of order or not whole.
    broken: bool,
}

impl ChecksumDisplay {
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            size: Size::new(width, height),
            sum: Fnv1a::new(),
            next_row: 0,
            calls: 0,
            broken: false,
        }
    }

    pub fn checksum(&self) -> u32 {
        self.sum.0
    }

    pub fn calls(&self) -> u32 {
        self.calls
    }

    /// Every row arrived, in order, each in one `fill_contiguous` call.
    pub fn is_complete(&self) -> bool {
        !self.broken && self.next_row == self.size.height && self.calls == self.size.height
    }
}

impl OriginDimensions for ChecksumDisplay {
    fn size(&self) -> Size {
        self.size
    }
}

impl DrawTarget for ChecksumDisplay {
    type Color = Rgb888;
    type Error = Infallible;

    /// Not how `draw_frame` should talk to a display: noted as broken.
    fn draw_iter<I>(&mut self, pixels: I) -> Result<(), Infallible>
    where
        I: IntoIterator<Item = Pixel<Rgb888>>,
    {
        for Pixel(_, color) in pixels {
            self.broken = true;
            self.sum.add(&[color.g()]);
        }
        Ok(())
    }

    fn fill_contiguous<I>(&mut self, area: &Rectangle, colors: I) -> Result<(), Infallible>
    where
        I: IntoIterator<Item = Rgb888>,
    {
        self.calls += 1;
        let whole_row = Rectangle::new(
            Point::new(0, self.next_row as i32),
            Size::new(self.size.width, 1),
        );
        if *area != whole_row {
            self.broken = true;
        }
        let mut count = 0;
        for color in colors.into_iter().take(self.size.width as usize) {
            if color.r() != color.g() || color.b() != color.g() {
                self.broken = true;
            }
            self.sum.add(&[color.g()]);
            count += 1;
        }
        if count != self.size.width {
            self.broken = true;
        }
        self.next_row += 1;
        Ok(())
    }
}
