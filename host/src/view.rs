//! Changes of view given on the command line, applied on top of a scene's
//! own camera: resolution scale, then pan, tilt and track.

use spherecast_core::{Camera, Field, Location, Vec3};

use crate::{Error, HostScene};

/// A change of view: `--scale`, `--pan`, `--tilt`, `--track`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct View {
    /// Multiplies width, height and focal length, so the framing stays and
    /// only the resolution changes. `None` leaves them as they are.
    pub scale: Option<f64>,
    /// Degrees added to the pan (positive: right).
    pub pan: f32,
    /// Degrees added to the tilt (positive: up).
    pub tilt: f32,
    /// Moves the eye in world coordinates.
    pub track: Vec3,
}

impl View {
    /// Applies the change to `scene`'s camera: scale first, then the moves
    /// in MODEL.md's order (pan, tilt, track).
    ///
    /// # Errors
    /// [`Error::Scale`] when a scaled size rounds outside `1..=16384`
    /// pixels.
    pub fn apply(&self, scene: &mut HostScene) -> Result<(), Error> {
        let cam = &mut scene.camera;
        if let Some(k) = self.scale {
            let size = |pixels: u32, field| {
                let scaled = (f64::from(pixels) * k).round();
                if (1.0..=f64::from(Camera::MAX_SIZE)).contains(&scaled) {
                    Ok(scaled as u32)
                } else {
                    Err(Error::Scale {
                        scale: k,
                        error: spherecast_core::Error::OutOfRange {
                            at: Location {
                                field,
                                sphere: None,
                            },
                            value: scaled,
                        },
                    })
                }
            };
            let width = size(cam.width, Field::Width)?;
            let height = size(cam.height, Field::Height)?;
            cam.width = width;
            cam.height = height;
            cam.focal_length = (f64::from(cam.focal_length) * k) as f32;
        }
        cam.pan(self.pan);
        cam.tilt(self.tilt);
        cam.track(self.track);
        Ok(())
    }
}

/// Moves the eye back along its view axis, just far enough that every
/// sphere lies inside the image (within the view's four side planes);
/// never forward. Spheres already inside leave the camera as it is.
pub fn fit(scene: &mut HostScene) {
    let cam = &scene.camera;
    let rotation = cam.rotation();
    let to_camera = rotation.transpose();
    let eye = cam.eye;
    let f = cam.focal_length;
    let (x, y) = (cam.width as f32 / 2.0, cam.height as f32 / 2.0);
    // Inward unit normals of the side planes through the eye.
    let planes = [
        Vec3::new(-f, 0.0, x),
        Vec3::new(f, 0.0, x),
        Vec3::new(0.0, -f, y),
        Vec3::new(0.0, f, y),
    ]
    .map(|n| n.normalize());
    let back = scene
        .spheres
        .iter()
        .flat_map(|s| {
            let c = to_camera * (s.center - eye);
            // Moving the eye back by d adds d to c.z: n.(c + d z) >= r.
            planes.map(|n| (s.radius - n.dot(c)) / n.z)
        })
        .fold(0.0f32, f32::max);
    if back > 0.0 && back.is_finite() {
        let axis = rotation * Vec3::Z;
        // A little more, so that rounding leaves every sphere inside.
        scene.camera.eye = eye - axis * (back * (1.0 + 1e-4));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset::preset;

    #[test]
    fn fit_brings_every_sphere_into_the_image() {
        use spherecast_core::{Material, Sphere};
        let mut scene = preset("fig3").unwrap();
        // Spheres beside, above and behind the eye.
        for c in [[400.0, 0.0, 50.0], [0.0, -300.0, 10.0], [30.0, 20.0, -80.0]] {
            let s = Sphere::new(Vec3::from_array(c), 7.0, Material::matte(1.0));
            scene.spheres.push(s);
        }
        let before = scene.camera.eye;
        fit(&mut scene);
        assert_ne!(scene.camera.eye, before);
        let frame = crate::HostFrame::new(&scene, spherecast_core::HitMode::Near).unwrap();
        // Every sphere is inside the four side planes of the view.
        let to_camera = scene.camera.rotation().transpose();
        let f = scene.camera.focal_length;
        let half = scene.camera.width as f32 / 2.0;
        for s in scene.spheres.iter() {
            let c = to_camera * (s.center - scene.camera.eye);
            // Inside the left/right and top/bottom planes, with rounding.
            let side = Vec3::new(-f, 0.0, half).normalize();
            let r = s.radius * (1.0 - 1e-4);
            for n in [side, Vec3::new(-side.x, 0.0, side.z)] {
                assert!(n.dot(c) >= r, "{c}");
            }
            let top = Vec3::new(0.0, -f, half).normalize();
            for n in [top, Vec3::new(0.0, -top.y, top.z)] {
                assert!(n.dot(c) >= r, "{c}");
            }
        }
        assert!(frame.width() > 0);
        // Fitting again changes (almost) nothing.
        let eye = scene.camera.eye;
        fit(&mut scene);
        assert!((scene.camera.eye - eye).length() < 1e-2, "{eye}");
    }

    #[test]
    fn scale_multiplies_size_and_focal_length_and_rounds() {
        let mut scene = preset("fig1").unwrap();
        let view = View {
            scale: Some(1.2345),
            ..View::default()
        };
        view.apply(&mut scene).unwrap();
        // 200 * 1.2345 = 246.9 rounds to 247; f = 20 * 1.2345.
        assert_eq!((scene.camera.width, scene.camera.height), (247, 247));
        assert!((scene.camera.focal_length - 24.69).abs() < 1e-4);
    }

    #[test]
    fn a_scale_that_rounds_to_no_pixels_names_the_field() {
        let mut scene = preset("fig1").unwrap();
        let view = View {
            scale: Some(0.002),
            ..View::default()
        };
        let message = view.apply(&mut scene).unwrap_err().to_string();
        assert!(message.contains("image.width = 0"), "{message}");
    }

    #[test]
    fn moves_add_to_the_files_camera() {
        let mut scene = preset("fig3").unwrap();
        let view = View {
            scale: None,
            pan: 5.0,
            tilt: -50.0,
            track: Vec3::new(1.0, 2.0, 3.0),
        };
        view.apply(&mut scene).unwrap();
        assert_eq!((scene.camera.pan, scene.camera.tilt), (20.0, -65.0));
        assert_eq!(scene.camera.eye, Vec3::new(1.0, 2.0, -17.0));
    }
}
