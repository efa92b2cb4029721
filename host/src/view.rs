//! Changes of view given on the command line, applied on top of a scene's
//! own camera: resolution scale, then pan, tilt and track.

use spherecast_core::{Camera, Field, Location, Vec3};

use crate::error::number;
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
    /// pixels or the scaled focal length leaves `f32`'s range;
    /// [`Error::View`] when a move takes the pan, tilt or eye beyond it.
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
            let f = cam.focal_length;
            if !(f.is_finite() && f > 0.0) {
                return Err(Error::Scale {
                    scale: k,
                    error: out_of_range(Field::FocalLength, f),
                });
            }
        }
        // Each move checked as it is made, so that the error names the
        // option, not a field of the file the user did not change.
        let moved = |option: String, field, value: f32| {
            if value.is_finite() {
                Ok(())
            } else {
                Err(Error::View {
                    option,
                    error: out_of_range(field, value),
                })
            }
        };
        cam.pan(self.pan);
        moved(format!("--pan {}", number(self.pan)), Field::Pan, cam.pan)?;
        cam.tilt(self.tilt);
        moved(
            format!("--tilt {}", number(self.tilt)),
            Field::Tilt,
            cam.tilt,
        )?;
        cam.track(self.track);
        let track = self.track.to_array().map(number).join(",");
        let eye = if cam.eye.is_finite() {
            0.0
        } else {
            f32::INFINITY
        };
        moved(format!("--track {track}"), Field::Eye, eye)?;
        Ok(())
    }
}

/// The error for `field` holding `value`: not finite, or out of range.
fn out_of_range(field: Field, value: f32) -> spherecast_core::Error {
    let at = Location {
        field,
        sphere: None,
    };
    if value.is_finite() {
        spherecast_core::Error::OutOfRange {
            at,
            value: f64::from(value),
        }
    } else {
        spherecast_core::Error::NotFinite(at)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset::preset;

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
