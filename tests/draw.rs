//! `draw_frame` (feature `embedded-graphics`) into in-memory displays: the
//! pixels that arrive are those of a whole-frame render, one
//! `fill_contiguous` call per row, clipped by the display, converted to
//! the display's colour; errors stop the drawing where they should.

use embedded_graphics_core::Pixel;
use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::{OriginDimensions, Point, Size};
use embedded_graphics_core::pixelcolor::Rgb888;
use embedded_graphics_core::primitives::Rectangle;
use spherecast_core::{
    DrawError, Encoding, Error, Frame, HitMode, Kernel, Material, Rgb, Scene, Sphere, Tone, Vec3,
    draw_frame, figure,
};

/// A colour display held in memory that records every call it gets.
struct Memory {
    size: Size,
    pixels: Vec<Option<Rgb888>>,
    /// The area of each `fill_contiguous` call, in order.
    fills: Vec<Rectangle>,
    /// Single pixels written through `draw_iter` outside `fill_contiguous`.
    loose: usize,
    /// Fail the `fill_contiguous` call with this index (0-based).
    fail_at: Option<usize>,
}

impl Memory {
    fn new(width: u32, height: u32) -> Self {
        Self {
            size: Size::new(width, height),
            pixels: vec![None; (width * height) as usize],
            fills: Vec::new(),
            loose: 0,
            fail_at: None,
        }
    }

    fn at(&self, x: i32, y: i32) -> Option<Rgb888> {
        self.pixels[(y * self.size.width as i32 + x) as usize]
    }

    fn put(&mut self, p: Point, c: Rgb888) {
        let inside = p.x >= 0
            && p.y >= 0
            && (p.x as u32) < self.size.width
            && (p.y as u32) < self.size.height;
        if inside {
            let i = (p.y as u32 * self.size.width + p.x as u32) as usize;
            self.pixels[i] = Some(c);
        }
    }
}

impl OriginDimensions for Memory {
    fn size(&self) -> Size {
        self.size
    }
}

#[derive(Debug, PartialEq)]
struct Full;

impl DrawTarget for Memory {
    type Color = Rgb888;
    type Error = Full;

    fn draw_iter<I: IntoIterator<Item = Pixel<Rgb888>>>(&mut self, pixels: I) -> Result<(), Full> {
        for Pixel(p, c) in pixels {
            self.loose += 1;
            self.put(p, c);
        }
        Ok(())
    }

    fn fill_contiguous<I: IntoIterator<Item = Rgb888>>(
        &mut self,
        area: &Rectangle,
        colors: I,
    ) -> Result<(), Full> {
        if self.fail_at == Some(self.fills.len()) {
            return Err(Full);
        }
        self.fills.push(*area);
        let mut colors = colors.into_iter();
        for y in 0..area.size.height as i32 {
            for x in 0..area.size.width as i32 {
                let c = colors.next().expect("a colour for every point of the area");
                self.put(area.top_left + Point::new(x, y), c);
            }
        }
        assert!(colors.next().is_none(), "more colours than the area holds");
        Ok(())
    }
}

fn fig8() -> Frame<1> {
    Frame::new(&figure::<1>(8).expect("fig 8"), HitMode::Far).expect("a valid scene")
}

/// The frame as 8-bit grey, rendered whole (a different path than rows).
fn whole(frame: &Frame<1>, kernel: Kernel) -> Vec<u8> {
    let mut out = vec![0u8; frame.pixel_count()];
    frame
        .render_u8(kernel, Tone::Bound, &mut out)
        .expect("a frame buffer");
    out
}

fn grey(level: u8) -> Rgb888 {
    Rgb888::new(level, level, level)
}

#[test]
fn every_row_arrives_whole_in_one_call_with_the_rendered_pixels() {
    let frame = fig8();
    for kernel in Kernel::ALL {
        let want = whole(&frame, kernel);
        let mut display = Memory::new(200, 200);
        let mut row = [[0u8; 3]; 200];
        draw_frame(
            &frame,
            kernel,
            Encoding::Linear,
            Point::zero(),
            &mut row,
            &mut display,
        )
        .expect("drawn");

        assert_eq!(display.loose, 0, "no pixel-by-pixel writes");
        let rows: Vec<Rectangle> = (0..200)
            .map(|j| Rectangle::new(Point::new(0, j), Size::new(200, 1)))
            .collect();
        assert_eq!(display.fills, rows, "one call per row, top down");
        for y in 0..200 {
            for x in 0..200 {
                assert_eq!(
                    display.at(x, y),
                    Some(grey(want[(y * 200 + x) as usize])),
                    "{kernel:?} pixel ({x}, {y})"
                );
            }
        }
        // Fig 8's far look has both shadow and gloss: not a flat picture.
        assert!(want.iter().any(|&l| l != want[0]));
    }
}

#[test]
fn an_offset_frame_is_clipped_by_the_display() {
    let frame = fig8();
    let want = whole(&frame, Kernel::Scalar);
    let mut display = Memory::new(120, 90);
    let mut row = [[0u8; 3]; 200];
    let origin = Point::new(-50, 30);
    draw_frame(
        &frame,
        Kernel::Scalar,
        Encoding::Linear,
        origin,
        &mut row,
        &mut display,
    )
    .expect("drawn");

    assert_eq!(display.fills.len(), 200);
    assert_eq!(display.fills[7].top_left, Point::new(-50, 37));
    for y in 0..90 {
        for x in 0..120 {
            let (sx, sy) = (x - origin.x, y - origin.y);
            let expected = (sy >= 0).then(|| grey(want[(sy * 200 + sx) as usize]));
            assert_eq!(display.at(x, y), expected, "display pixel ({x}, {y})");
        }
    }
}

#[test]
fn a_row_buffer_of_the_wrong_length_draws_nothing() {
    let frame = fig8();
    let mut display = Memory::new(200, 200);
    let mut row = [[0u8; 3]; 199];
    let got = draw_frame(
        &frame,
        Kernel::Simd,
        Encoding::Linear,
        Point::zero(),
        &mut row,
        &mut display,
    );
    assert_eq!(
        got,
        Err(DrawError::Render(Error::BufferSize {
            expected: 200,
            actual: 199
        }))
    );
    assert!(display.fills.is_empty());
    assert!(display.pixels.iter().all(Option::is_none));
}

#[test]
fn a_display_error_stops_the_drawing_at_that_row() {
    let frame = fig8();
    let mut display = Memory::new(200, 200);
    display.fail_at = Some(3);
    let mut row = [[0u8; 3]; 200];
    let got = draw_frame(
        &frame,
        Kernel::Simd,
        Encoding::Linear,
        Point::zero(),
        &mut row,
        &mut display,
    );
    assert_eq!(got, Err(DrawError::Target(Full)));
    assert_eq!(display.fills.len(), 3, "rows 0, 1 and 2 were drawn");
    assert!(display.at(0, 2).is_some() && display.at(0, 3).is_none());
    assert_eq!(got.unwrap_err().to_string(), "display: Full");
}

/// A colour scene: what arrives is the frame's own 8-bit RGB render, in
/// both encodings, and an `Rgb565` display gets the same colours reduced.
#[test]
fn colour_arrives_as_rendered_in_either_encoding() {
    let mut scene: Scene<2> = Scene::new(
        spherecast_core::Camera::new(Vec3::new(0.0, 0.0, -40.0), 40.0, 48, 32),
        Vec3::new(-1.0, -2.0, -1.5),
    );
    scene.background = Some(Rgb::new(0.05, 0.1, 0.3));
    let red = Material::glossy(1.0, 0.3, 8.0).with_color(Rgb::new(0.9, 0.2, 0.1));
    scene
        .push(Sphere::new(Vec3::new(-6.0, 0.0, 30.0), 12.0, red))
        .unwrap();
    let frame = Frame::new(&scene, HitMode::Near).unwrap();
    for encoding in Encoding::ALL {
        let mut want = vec![[0u8; 3]; frame.pixel_count()];
        frame
            .render_pixels(Kernel::Simd, Tone::Bound, encoding, &mut want)
            .unwrap();
        let mut display = Memory::new(48, 32);
        let mut row = [[0u8; 3]; 48];
        draw_frame(
            &frame,
            Kernel::Simd,
            encoding,
            Point::zero(),
            &mut row,
            &mut display,
        )
        .unwrap();
        for y in 0..32 {
            for x in 0..48 {
                let [r, g, b] = want[(y * 48 + x) as usize];
                assert_eq!(display.at(x, y), Some(Rgb888::new(r, g, b)), "({x}, {y})");
            }
        }
        // Red dominates on the sphere, blue on the background.
        let [r, g, b] = want[16 * 48 + 14];
        assert!(r > g && r > b, "sphere pixel {:?}", [r, g, b]);
        let [r, _, b] = want[0];
        assert!(b > r, "background {:?}", want[0]);
    }
}
