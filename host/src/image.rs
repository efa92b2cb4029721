//! Writing rendered frames to image files.

use std::io::{self, Write};

/// Encodes an 8-bit grayscale image as PNG into `out`.
///
/// # Errors
/// Any I/O or encoder error.
pub fn write_png_u8(out: impl Write, width: u32, height: u32, pixels: &[u8]) -> io::Result<()> {
    let mut encoder = png::Encoder::new(out, width, height);
    encoder.set_color(png::ColorType::Grayscale);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(io::Error::other)?;
    writer.write_image_data(pixels).map_err(io::Error::other)?;
    writer.finish().map_err(io::Error::other)
}
