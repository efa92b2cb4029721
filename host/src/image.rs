//! Encoding rendered frames as image files: PNG (8- and 16-bit, grey or
//! RGB, tagged with their encoding) and PFM (linear float brightness, one
//! channel or three); and laying images out on a [`ContactSheet`].

use std::io::{self, Write};

use spherecast_core::{Encoding, Rgb};

/// The layout of a PNG's samples and how they are encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PngKind {
    /// One sample per pixel (grey) or three (RGB).
    pub rgb: bool,
    /// Linear values (tagged `gAMA` 1.0) or sRGB-encoded (tagged `sRGB`).
    pub encoding: Encoding,
}

impl PngKind {
    /// One linear grey sample per pixel.
    pub const GREY: PngKind = PngKind {
        rgb: false,
        encoding: Encoding::Linear,
    };
}

/// Encodes 8-bit samples (`width * height` of them, times three for RGB)
/// as a PNG of `kind` into `out`.
///
/// # Errors
/// Any I/O or encoder error (a sample count that does not match is an
/// encoder error).
pub fn write_png8(
    out: impl Write,
    width: u32,
    height: u32,
    kind: PngKind,
    samples: &[u8],
) -> io::Result<()> {
    write_png(out, width, height, png::BitDepth::Eight, kind, samples)
}

/// Encodes 16-bit samples as a PNG of `kind` (see [`write_png8`]).
///
/// # Errors
/// As [`write_png8`].
pub fn write_png16(
    out: impl Write,
    width: u32,
    height: u32,
    kind: PngKind,
    samples: &[u16],
) -> io::Result<()> {
    // PNG stores 16-bit samples big-endian.
    let bytes: Vec<u8> = samples.iter().flat_map(|p| p.to_be_bytes()).collect();
    write_png(out, width, height, png::BitDepth::Sixteen, kind, &bytes)
}

/// Encodes an 8-bit grayscale image as PNG into `out`.
///
/// # Errors
/// Any I/O or encoder error (a pixel count that is not `width * height`
/// is an encoder error).
pub fn write_png_u8(out: impl Write, width: u32, height: u32, pixels: &[u8]) -> io::Result<()> {
    write_png8(out, width, height, PngKind::GREY, pixels)
}

/// Encodes a 16-bit grayscale image as PNG into `out`.
///
/// # Errors
/// As [`write_png_u8`].
pub fn write_png_u16(out: impl Write, width: u32, height: u32, pixels: &[u16]) -> io::Result<()> {
    write_png16(out, width, height, PngKind::GREY, pixels)
}

fn write_png(
    out: impl Write,
    width: u32,
    height: u32,
    depth: png::BitDepth,
    kind: PngKind,
    data: &[u8],
) -> io::Result<()> {
    let mut encoder = png::Encoder::new(out, width, height);
    encoder.set_color(if kind.rgb {
        png::ColorType::Rgb
    } else {
        png::ColorType::Grayscale
    });
    encoder.set_depth(depth);
    // Say what the samples hold, so that colour-managed viewers show them
    // right: linear light (gamma 1), or sRGB.
    match kind.encoding {
        Encoding::Srgb => encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual),
        _ => encoder.set_source_gamma(png::ScaledFloat::new(1.0)),
    }
    let mut writer = encoder.write_header().map_err(io::Error::other)?;
    writer.write_image_data(data).map_err(io::Error::other)?;
    writer.finish().map_err(io::Error::other)
}

/// Writes linear brightness (row-major, top row first) as a grayscale PFM:
/// the `Pf` header, a negative scale (little-endian samples), then the
/// rows from the bottom of the image to the top, as the format orders them.
///
/// # Errors
/// Any I/O error, or [`io::ErrorKind::InvalidInput`] when
/// `brightness.len()` is not `width * height`.
pub fn write_pfm(
    mut out: impl Write,
    width: u32,
    height: u32,
    brightness: &[f32],
) -> io::Result<()> {
    let width_px = width as usize;
    if brightness.len() != width_px * height as usize {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "brightness buffer does not match the image size",
        ));
    }
    write!(out, "Pf\n{width} {height}\n-1.0\n")?;
    let mut line = Vec::with_capacity(width_px * 4);
    for row in brightness.chunks_exact(width_px.max(1)).rev() {
        line.clear();
        line.extend(row.iter().flat_map(|b| b.to_le_bytes()));
        out.write_all(&line)?;
    }
    out.flush()
}

/// Writes linear colour (row-major, top row first) as a three-channel PFM
/// (`PF`), laid out as [`write_pfm`] lays out its one channel.
///
/// # Errors
/// As [`write_pfm`].
pub fn write_pfm_rgb(
    mut out: impl Write,
    width: u32,
    height: u32,
    colour: &[Rgb],
) -> io::Result<()> {
    let width_px = width as usize;
    if colour.len() != width_px * height as usize {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "colour buffer does not match the image size",
        ));
    }
    write!(out, "PF\n{width} {height}\n-1.0\n")?;
    let mut line = Vec::with_capacity(width_px * 12);
    for row in colour.chunks_exact(width_px.max(1)).rev() {
        line.clear();
        line.extend(
            row.iter()
                .flat_map(|c| c.to_array())
                .flat_map(f32::to_le_bytes),
        );
        out.write_all(&line)?;
    }
    out.flush()
}

/// Images laid out in a grid of equal cells, in reading order, with a
/// gap of background around and between them: the figures' overview.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactSheet<T> {
    cell: (u32, u32),
    columns: u32,
    gap: u32,
    width: u32,
    height: u32,
    pixels: Vec<T>,
}

impl<T: Copy> ContactSheet<T> {
    /// The size of a sheet of `tiles` cells of `cell` pixels, `columns`
    /// to a row (at least one), with `gap` pixels between and around
    /// them; `None` when it does not fit in `u32`.
    pub fn size(tiles: u32, cell: (u32, u32), columns: u32, gap: u32) -> Option<(u32, u32)> {
        let columns = columns.clamp(1, tiles.max(1));
        let rows = tiles.div_ceil(columns);
        let side =
            |count: u32, cell: u32| count.checked_mul(cell.checked_add(gap)?)?.checked_add(gap);
        Some((side(columns, cell.0)?, side(rows, cell.1)?))
    }

    /// A sheet of `background` for `tiles` cells (see [`ContactSheet::size`]).
    ///
    /// # Panics
    /// When the size does not fit in `u32`; check it with
    /// [`ContactSheet::size`] first.
    pub fn new(tiles: u32, cell: (u32, u32), columns: u32, gap: u32, background: T) -> Self {
        let (width, height) = Self::size(tiles, cell, columns, gap).expect("sheet size fits");
        Self {
            cell,
            columns: columns.clamp(1, tiles.max(1)),
            gap,
            width,
            height,
            pixels: vec![background; width as usize * height as usize],
        }
    }

    /// Copies a `width x height` image (row-major) into cell `index`, at
    /// the cell's top left; whatever falls outside the cell is cut off.
    pub fn place(&mut self, index: u32, (width, height): (u32, u32), image: &[T]) {
        let (cell_w, cell_h) = self.cell;
        let x0 = self.gap + index % self.columns * (cell_w + self.gap);
        let y0 = self.gap + index / self.columns * (cell_h + self.gap);
        if y0 >= self.height {
            return;
        }
        let (w, h) = (width.min(cell_w) as usize, height.min(cell_h) as usize);
        for (j, row) in image
            .chunks_exact(width.max(1) as usize)
            .take(h)
            .enumerate()
        {
            let start = (y0 as usize + j) * self.width as usize + x0 as usize;
            self.pixels[start..start + w].copy_from_slice(&row[..w]);
        }
    }

    /// The sheet's width and height in pixels.
    pub fn dimensions(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The sheet's pixels, row-major.
    pub fn pixels(&self) -> &[T] {
        &self.pixels
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_contact_sheet_puts_cells_in_reading_order_between_gaps() {
        assert_eq!(
            ContactSheet::<u8>::size(10, (200, 200), 5, 4),
            Some((1024, 412))
        );
        // Fewer tiles than columns: one row of just those.
        assert_eq!(ContactSheet::<u8>::size(3, (2, 1), 5, 1), Some((10, 3)));
        assert_eq!(ContactSheet::<u8>::size(2, (u32::MAX, 1), 2, 1), None);
        let mut sheet = ContactSheet::new(3, (2, 2), 2, 1, 9u8);
        assert_eq!(sheet.dimensions(), (7, 7));
        sheet.place(0, (2, 2), &[1, 2, 3, 4]);
        // A smaller image sits at its cell's top left.
        sheet.place(2, (1, 1), &[5]);
        #[rustfmt::skip]
        let expected = [
            9, 9, 9, 9, 9, 9, 9,
            9, 1, 2, 9, 9, 9, 9,
            9, 3, 4, 9, 9, 9, 9,
            9, 9, 9, 9, 9, 9, 9,
            9, 5, 9, 9, 9, 9, 9,
            9, 9, 9, 9, 9, 9, 9,
            9, 9, 9, 9, 9, 9, 9,
        ];
        assert_eq!(sheet.pixels(), expected);
    }

    #[test]
    fn pfm_puts_the_bottom_row_first_little_endian() {
        let mut bytes = Vec::new();
        // Top row 1, 2; bottom row 3, 4.
        write_pfm(&mut bytes, 2, 2, &[1.0, 2.0, 3.0, 4.0]).unwrap();
        let header = b"Pf\n2 2\n-1.0\n";
        assert_eq!(&bytes[..header.len()], header);
        let samples: Vec<f32> = bytes[header.len()..]
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(samples, [3.0, 4.0, 1.0, 2.0]);
    }

    #[test]
    fn sixteen_bit_png_round_trips() {
        let mut bytes = Vec::new();
        write_png_u16(&mut bytes, 3, 1, &[0, 258, 65535]).unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(info.bit_depth, png::BitDepth::Sixteen);
        assert_eq!(&buf[..info.buffer_size()], &[0, 0, 1, 2, 255, 255]);
    }

    #[test]
    fn a_wrong_pixel_count_is_an_error() {
        assert!(write_pfm(Vec::new(), 2, 2, &[0.0; 3]).is_err());
        assert!(write_png_u8(Vec::new(), 2, 2, &[0; 3]).is_err());
    }
}
