//! The pinhole camera of the report: an eye, a retina plane at the focal
//! length, and pan / tilt rotations about the eye.

use glam::{DMat3, DVec3, Mat3, Vec3};

use crate::math;

/// A camera: eye position, orientation and retina.
///
/// Coordinates are x right, y down, z forward. Pixel `(i, j)` looks along
/// `R q` with `q = (i + 0.5 - W/2, j + 0.5 - H/2, f)` and
/// `R = Ry(pan) * Rx(tilt)` (see `MODEL.md`). Fields are plain data; they
/// are checked when a [`Frame`](crate::Frame) is prepared.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The eye (viewpoint) in world coordinates.
    pub eye: Vec3,
    /// Pan in degrees; positive turns the view toward +x (right).
    pub pan: f32,
    /// Tilt in degrees; positive turns the view toward -y (up).
    pub tilt: f32,
    /// Distance from the eye to the retina plane, in pixels (`> 0`).
    pub focal_length: f32,
    /// Image width in pixels (`1..=16384`).
    pub width: u32,
    /// Image height in pixels (`1..=16384`).
    pub height: u32,
}

impl Camera {
    /// The largest width or height a camera may have.
    pub const MAX_SIZE: u32 = 16384;

    /// A camera looking along +z with no pan or tilt.
    pub const fn new(eye: Vec3, focal_length: f32, width: u32, height: u32) -> Self {
        Self {
            eye,
            pan: 0.0,
            tilt: 0.0,
            focal_length,
            width,
            height,
        }
    }

    /// Moves the eye (and the retina with it) by `v` in world coordinates.
    pub fn track(&mut self, v: Vec3) {
        self.eye += v;
    }

    /// Turns the camera about its eye by `degrees` (positive: right).
    pub fn pan(&mut self, degrees: f32) {
        self.pan += degrees;
    }

    /// Turns the camera about its eye by `degrees` (positive: up).
    pub fn tilt(&mut self, degrees: f32) {
        self.tilt += degrees;
    }

    /// The camera-to-world rotation `R = Ry(pan) * Rx(tilt)`.
    pub fn rotation(&self) -> Mat3 {
        let (sp, cp) = math::sin_cos_degrees(self.pan);
        let (st, ct) = math::sin_cos_degrees(self.tilt);
        // Written out as the report's matrices (columns listed), so the
        // sign conventions can be checked against MODEL.md by eye.
        let ry = Mat3::from_cols(
            Vec3::new(cp, 0.0, -sp),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(sp, 0.0, cp),
        );
        let rx = Mat3::from_cols(
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, ct, st),
            Vec3::new(0.0, -st, ct),
        );
        ry * rx
    }

    /// The rotation in `f64`, before rounding: the frame moves the spheres
    /// into camera space with it, so that the camera's orientation is not
    /// rounded into every far sphere's position (and a host fitting the
    /// view to its spheres can use the same).
    pub fn rotation_f64(&self) -> DMat3 {
        let (sp, cp) = math::sin_cos_degrees64(self.pan);
        let (st, ct) = math::sin_cos_degrees64(self.tilt);
        let ry = DMat3::from_cols(
            DVec3::new(cp, 0.0, -sp),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(sp, 0.0, cp),
        );
        let rx = DMat3::from_cols(
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, ct, st),
            DVec3::new(0.0, -st, ct),
        );
        ry * rx
    }

    /// The camera-space retina point of pixel `(i, j)`.
    pub fn retina_point(&self, i: u32, j: u32) -> Vec3 {
        Vec3::new(
            i as f32 + 0.5 - self.width as f32 / 2.0,
            j as f32 + 0.5 - self.height as f32 / 2.0,
            self.focal_length,
        )
    }

    /// The world-space ray direction of pixel `(i, j)`: `R q`, not
    /// normalised, so that `t = 1` lies on the retina.
    pub fn ray_direction(&self, i: u32, j: u32) -> Vec3 {
        self.rotation() * self.retina_point(i, j)
    }

    /// Number of pixels, `width * height`.
    pub const fn pixel_count(&self) -> usize {
        self.width as usize * self.height as usize
    }
}
