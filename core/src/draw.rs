//! Streaming a frame into an `embedded-graphics` display, one row per
//! `fill_contiguous` call, with no framebuffer (feature `embedded-graphics`).
//!
//! A display driver's `fill_contiguous` usually sets a window and streams
//! the pixels of it, so one call per row is the natural unit: the whole
//! memory cost is the caller's row buffer of `width` bytes.

use core::fmt;

use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::{Point, Size};
use embedded_graphics_core::pixelcolor::Rgb888;
use embedded_graphics_core::primitives::Rectangle;

use crate::frame::Search;
use crate::{Encoding, Error, FrameOf, Kernel};

/// Why [`draw_frame`] stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DrawError<E> {
    /// The frame could not be rendered into the row buffer (its length is
    /// not the frame's width). Nothing was drawn.
    Render(Error),
    /// The display returned this error; the rows before it were drawn.
    Target(E),
}

impl<E: fmt::Debug> fmt::Display for DrawError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DrawError::Render(e) => write!(f, "render: {e}"),
            DrawError::Target(e) => write!(f, "display: {e:?}"),
        }
    }
}

impl<E: fmt::Debug> core::error::Error for DrawError<E> {}

/// Draws `frame` into `target` with its top-left pixel at `top_left`, as
/// 8-bit `bound`-toned colour ([`Frame::render_row_rgb8`], in `encoding`)
/// converted to the target's colour: any colour that converts from
/// `Rgb888`, such as an `Rgb565` display's (or `Gray8`, which takes the
/// luma).
///
/// Each row is rendered into `row` (which must hold exactly
/// `frame.width()` pixels, three bytes each) and handed to the target in one
/// [`DrawTarget::fill_contiguous`] call covering that row; clipping to the
/// display is the target's business, as everywhere in embedded-graphics.
///
/// ```
/// use core::convert::Infallible;
/// use embedded_graphics_core::prelude::*;
/// use embedded_graphics_core::pixelcolor::{Rgb565, RgbColor};
/// use spherecast_core::{DrawError, Encoding, Frame, HitMode, Kernel, draw_frame, figure};
///
/// /// A display that only adds up what it is sent.
/// struct Sum(u64);
/// impl OriginDimensions for Sum {
///     fn size(&self) -> Size { Size::new(200, 200) }
/// }
/// impl DrawTarget for Sum {
///     type Color = Rgb565;
///     type Error = Infallible;
///     fn draw_iter<I: IntoIterator<Item = Pixel<Rgb565>>>(&mut self, px: I) -> Result<(), Infallible> {
///         px.into_iter().for_each(|Pixel(_, c)| self.0 += u64::from(c.g()));
///         Ok(())
///     }
/// }
///
/// let frame = Frame::new(&figure::<1>(1).unwrap(), HitMode::Near).map_err(DrawError::Render)?;
/// let mut row = [[0u8; 3]; 200];
/// let mut display = Sum(0);
/// draw_frame(&frame, Kernel::Auto, Encoding::Linear, Point::zero(), &mut row, &mut display)?;
/// assert!(display.0 > 0);
/// # Ok::<(), DrawError<Infallible>>(())
/// ```
///
/// # Errors
/// [`DrawError::Render`] with [`Error::BufferSize`] when `row` is not the
/// frame's width (checked before anything is drawn); [`DrawError::Target`]
/// with the first error the display returns.
// The bound is the crate's own trait on purpose: the frames it admits are
// the crate's (`Frame<N>`, `FrameIn<S>`).
#[allow(private_bounds)]
pub fn draw_frame<F: Search, D>(
    frame: &FrameOf<F>,
    kernel: Kernel,
    encoding: Encoding,
    top_left: Point,
    row: &mut [[u8; 3]],
    target: &mut D,
) -> Result<(), DrawError<D::Error>>
where
    D: DrawTarget,
    D::Color: From<Rgb888>,
{
    if row.len() != frame.width() as usize {
        return Err(DrawError::Render(Error::BufferSize {
            expected: frame.width() as usize,
            actual: row.len(),
        }));
    }
    let size = Size::new(frame.width(), 1);
    for j in 0..frame.height() {
        frame
            .render_row_rgb8(kernel, j, encoding, row)
            .map_err(DrawError::Render)?;
        let area = Rectangle::new(top_left + Point::new(0, j as i32), size);
        let colors = row
            .iter()
            .map(|&[r, g, b]| D::Color::from(Rgb888::new(r, g, b)));
        target
            .fill_contiguous(&area, colors)
            .map_err(DrawError::Target)?;
    }
    Ok(())
}
