//! Fitting a camera to its spheres: the eye moved back along its view axis
//! until every sphere is wholly in the image.
//!
//! The camera (MODEL.md, "Camera") sees the pyramid with its apex at the
//! eye through the retina's rectangle: in camera space, the four side
//! planes through the eye and the edges `x = ±W/2`, `y = ±H/2` of the
//! retina at `z = f`. A sphere's silhouette lies in the image exactly when
//! the sphere lies in that pyramid, that is when its centre is at least
//! its radius inside each side plane; such a sphere is also wholly in
//! front of the eye. Moving the eye back by `d` along the view axis adds
//! `d` to every centre's camera-space `z`, so each plane's condition is
//! linear in `d` and the smallest move is the largest of their solutions.

use glam::{DMat3, DVec3};
use spherecast_core::{Camera, Sphere, Vec3};

/// The camera with its eye moved back along its view axis (pan, tilt,
/// focal length and size kept) by the least distance that puts every
/// sphere wholly inside the image: in front of the eye, its silhouette
/// inside the image rectangle (touching an edge counts as inside).
///
/// Spheres that are all inside already leave the camera exactly as it is:
/// the eye is never moved forward. The distance is found in `f64`; the
/// eye is then rounded to `f32` and, where that rounding would leave a
/// sphere a hair outside, moved back by the few units in the last place
/// that it takes.
///
/// No spheres, or a camera with no image (`focal_length <= 0`, a zero
/// width or height), give the camera back unchanged too. `None`: no eye
/// within `f32`'s range holds every sphere (a sphere as far out as
/// `3e38`, or an eye deep inside one of such a radius), or the values are
/// not finite.
pub fn fit(camera: &Camera, spheres: &[Sphere]) -> Option<Camera> {
    let Some(view) = View::new(camera) else {
        return Some(*camera);
    };
    let need = view.needed(camera.eye, spheres);
    if need.is_nan() || need == f64::INFINITY {
        return None;
    }
    if need <= 0.0 {
        return Some(*camera);
    }
    let axis = view.to_world.z_axis;
    let eye = camera.eye.as_dvec3();
    let mut back = need;
    let mut fitted = *camera;
    // The f64 distance is exact up to rounding; the f32 eye may still
    // miss by an ulp, so step back by what is left (at least an ulp of
    // the eye) until nothing is.
    for _ in 0..64 {
        fitted.eye = (eye - axis * back).as_vec3();
        let left = view.needed(fitted.eye, spheres);
        if left <= 0.0 {
            // (A move past f32's range helps nobody.)
            return fitted.eye.is_finite().then_some(fitted);
        }
        let ulp = f64::from(fitted.eye.abs().max_element().max(f32::MIN_POSITIVE)) * 2f64.powi(-23);
        back += left.max(ulp);
    }
    // Still a sphere out after every step back.
    None
}

/// The camera's orientation and the inward unit normals of its view's
/// four side planes, in camera space.
struct View {
    to_world: DMat3,
    planes: [DVec3; 4],
}

impl View {
    fn new(camera: &Camera) -> Option<Self> {
        let f = f64::from(camera.focal_length);
        let (w, h) = (
            f64::from(camera.width) / 2.0,
            f64::from(camera.height) / 2.0,
        );
        if !(f > 0.0 && f.is_finite() && w > 0.0 && h > 0.0) {
            return None;
        }
        // Left, right, top and bottom: each contains the eye and one edge
        // of the retina rectangle, and has the view axis on its inner side.
        let planes = [
            DVec3::new(f, 0.0, w),
            DVec3::new(-f, 0.0, w),
            DVec3::new(0.0, f, h),
            DVec3::new(0.0, -f, h),
        ]
        .map(DVec3::normalize);
        Some(Self {
            to_world: camera.rotation_f64(),
            planes,
        })
    }

    /// How far the eye at `eye` must move back for every sphere to be
    /// inside (`<= 0` when they are; NaN for non-finite input).
    fn needed(&self, eye: Vec3, spheres: &[Sphere]) -> f64 {
        let to_camera = self.to_world.transpose();
        let eye = eye.as_dvec3();
        let mut need = f64::NEG_INFINITY;
        for s in spheres {
            let c = to_camera * (s.center.as_dvec3() - eye);
            let r = f64::from(s.radius);
            for n in &self.planes {
                // Inside the plane by at least r once back by d:
                // n.(c + d z) >= r, and n.z > 0.
                let d = (r - n.dot(c)) / n.z;
                if d.is_nan() {
                    return f64::NAN;
                }
                need = need.max(d);
            }
        }
        need
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use spherecast_core::Material;

    fn ball(x: f32, y: f32, z: f32, r: f32) -> Sphere {
        Sphere::new(Vec3::new(x, y, z), r, Material::matte(1.0))
    }

    /// Where points of each sphere's silhouette (the circle where the
    /// rays from the eye touch it) land on the retina, in pixels from
    /// the image's top-left corner, from the camera's own f32 rotation:
    /// `None` for a sphere not wholly in front of the eye.
    fn silhouettes(camera: &Camera, spheres: &[Sphere]) -> Vec<Option<Vec<(f64, f64)>>> {
        let to_camera = camera.rotation().transpose().as_dmat3();
        let f = f64::from(camera.focal_length);
        let (w, h) = (f64::from(camera.width), f64::from(camera.height));
        spheres
            .iter()
            .map(|s| {
                let c = to_camera * (s.center.as_dvec3() - camera.eye.as_dvec3());
                let r = f64::from(s.radius);
                let d2 = c.length_squared();
                if d2 <= r * r {
                    return None;
                }
                // The circle of tangency: centre c (1 - r²/|c|²), radius
                // r sqrt(|c|² - r²) / |c|, in the plane normal to c.
                let centre = c * (1.0 - r * r / d2);
                let radius = r * (d2 - r * r).sqrt() / d2.sqrt();
                let u = c.normalize().any_orthonormal_vector();
                let v = c.normalize().cross(u);
                let mut points = Vec::new();
                for k in 0..3600 {
                    let a = f64::from(k) * std::f64::consts::TAU / 3600.0;
                    let p = centre + (u * a.cos() + v * a.sin()) * radius;
                    if p.z <= 0.0 {
                        return None;
                    }
                    points.push((f * p.x / p.z + w / 2.0, f * p.y / p.z + h / 2.0));
                }
                Some(points)
            })
            .collect()
    }

    /// How far past the image's edges the farthest silhouette point
    /// lands, in pixels (negative: that far inside); infinite for a
    /// sphere behind or around the eye.
    fn overshoot(camera: &Camera, spheres: &[Sphere]) -> f64 {
        let (w, h) = (f64::from(camera.width), f64::from(camera.height));
        silhouettes(camera, spheres)
            .into_iter()
            .map(|points| match points {
                None => f64::INFINITY,
                Some(points) => points
                    .into_iter()
                    .map(|(x, y)| (-x).max(x - w).max(-y).max(y - h))
                    .fold(f64::NEG_INFINITY, f64::max),
            })
            .fold(f64::NEG_INFINITY, f64::max)
    }

    fn cameras() -> Vec<Camera> {
        let mut cameras = Vec::new();
        for (pan, tilt) in [(0.0, 0.0), (15.0, -15.0), (-120.0, 40.0), (380.0, -95.0)] {
            for (w, h, f) in [(200, 200, 20.0), (320, 90, 400.0), (64, 256, 64.0)] {
                let mut camera = Camera::new(Vec3::new(3.0, -7.0, -20.0), f, w, h);
                camera.pan = pan;
                camera.tilt = tilt;
                cameras.push(camera);
            }
        }
        cameras
    }

    /// Spheres all about: beside, above, behind and around the eye.
    fn scatter() -> Vec<Sphere> {
        vec![
            ball(100.0, 100.0, 200.0, 100.0),
            ball(400.0, 0.0, 50.0, 7.0),
            ball(0.0, -300.0, 10.0, 7.0),
            ball(30.0, 20.0, -80.0, 7.0),
            ball(3.0, -7.0, -20.0, 1.0),
            ball(-50.0, 60.0, 5.0, 30.0),
        ]
    }

    #[test]
    fn every_silhouette_is_inside_after_fit_and_the_move_is_the_least() {
        for camera in cameras() {
            let spheres = scatter();
            assert!(overshoot(&camera, &spheres) > 0.0, "{camera:?}");
            let fitted = fit(&camera, &spheres).unwrap();
            let inside = overshoot(&fitted, &spheres);
            // Inside, up to the f32 rotation the test projects with.
            assert!(inside <= 1e-3, "{camera:?}: {inside} px outside");
            // Touching: some sphere's silhouette reaches an edge.
            assert!(inside > -1e-2, "{camera:?}: {inside} px to spare");
            // Only the eye moved, and back along the view axis.
            let axis = camera.rotation() * Vec3::Z;
            let moved = fitted.eye - camera.eye;
            assert!(
                moved.dot(axis) < 0.0 && moved.cross(axis).length() <= 1e-4 * moved.length(),
                "{camera:?} moved by {moved}"
            );
            let kept = |c: &Camera| (c.pan, c.tilt, c.focal_length, c.width, c.height);
            assert_eq!(kept(&fitted), kept(&camera));
            // A little less far back and some sphere is outside.
            let mut closer = fitted;
            closer.eye += -moved * 1e-3;
            assert!(overshoot(&closer, &spheres) > 0.0, "{camera:?}");
            // Fitting again changes nothing.
            assert_eq!(fit(&fitted, &spheres), Some(fitted), "{camera:?}");
        }
    }

    #[test]
    fn a_scene_already_inside_is_unchanged() {
        for camera in cameras() {
            let axis = camera.rotation() * Vec3::Z;
            // Small spheres on the view axis, well in front.
            let spheres: Vec<Sphere> = (1..5)
                .map(|k| {
                    let c = camera.eye + axis * (100.0 * k as f32);
                    ball(c.x, c.y, c.z, 1.0)
                })
                .collect();
            assert!(overshoot(&camera, &spheres) < 0.0);
            assert_eq!(fit(&camera, &spheres), Some(camera));
        }
        // A move past f32's range (3e38 off the axis in a view of half
        // width 0.4 needs 7.5e38): no camera.
        let camera = cameras()[1];
        assert_eq!((camera.width, camera.focal_length), (320, 400.0));
        let vast = [ball(3e38, 0.0, 0.0, 1.0), ball(-3e38, 0.0, 0.0, 1.0)];
        assert_eq!(fit(&camera, &vast), None);
        // No spheres, and cameras with no image.
        let camera = cameras()[0];
        assert_eq!(fit(&camera, &[]), Some(camera));
        let spheres = scatter();
        for mut odd in [camera, camera, camera] {
            odd.focal_length = 0.0;
            assert_eq!(fit(&odd, &spheres), Some(odd));
            odd.focal_length = 1.0;
            odd.width = 0;
            assert_eq!(fit(&odd, &spheres), Some(odd));
        }
    }

    #[test]
    fn one_sphere_off_to_the_side_is_framed_to_the_edge() {
        // The old CLI test's scene: a 64 px image, f = 120, one sphere
        // far to the right. Worked by hand: the right plane's inward
        // normal is (-f, 0, W/2) / |.|; the sphere at camera-space
        // (200, 0, 60 + d) is inside it once -120*200 + 32*(60 + d) >=
        // 40 * sqrt(120^2 + 32^2).
        let camera = Camera::new(Vec3::new(0.0, 0.0, -20.0), 120.0, 64, 64);
        let spheres = [ball(200.0, 0.0, 40.0, 40.0)];
        let fitted = fit(&camera, &spheres).unwrap();
        let d = (40.0 * (120f64.powi(2) + 32f64.powi(2)).sqrt() + 120.0 * 200.0) / 32.0 - 60.0;
        assert!(
            (f64::from(camera.eye.z - fitted.eye.z) - d).abs() < 1e-3,
            "moved {} instead of {d}",
            camera.eye.z - fitted.eye.z
        );
        assert_eq!((fitted.eye.x, fitted.eye.y), (0.0, 0.0));
    }

    #[test]
    fn far_and_huge_scenes_stay_exact() {
        // Far from the origin, the eye's rounding to f32 matters: the
        // fitted eye must still hold every sphere.
        let camera = Camera::new(Vec3::new(1e6, -2e6, 3e6), 800.0, 640, 480);
        let spheres: Vec<Sphere> = (0..20)
            .map(|k| {
                ball(
                    1e6 + k as f32 * 37.0,
                    -2e6 + (k % 3) as f32 * 11.0,
                    3e6 + 50.0,
                    5.0,
                )
            })
            .collect();
        let fitted = fit(&camera, &spheres).unwrap();
        assert!(fitted.eye.z < camera.eye.z);
        assert!(overshoot(&fitted, &spheres) <= 1e-2);
        assert_eq!(fit(&fitted, &spheres), Some(fitted));
    }
}
