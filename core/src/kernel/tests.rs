//! The hit parameter `t` itself, which the public API does not expose.

use glam::Vec3;

use super::ray::{Rays, Sample};
use super::trace;
use crate::{Camera, Frame, HitMode, Kernel, Material, Scene, Sphere};

/// The centre ray of a 1x1 image: its direction, and the sphere and `t` it
/// hits, through the kernels' own search.
fn centre_ray(scene: &Scene<2>, hit: HitMode) -> (Vec3, Option<(usize, f32)>) {
    let frame = Frame::for_kernel(scene, hit, Kernel::Scalar).unwrap();
    let pre = frame.prepared();
    let q = Rays::new(&pre, 0, Sample::CENTRE).at::<f32>(0);
    let d = Vec3::new(q.x, q.y, q.z);
    let (index, t) = trace::nearest_every(&pre, q);
    (d, t.is_finite().then_some((index as usize, t)))
}

/// A scene whose frame scalings are both exactly 1 (the scene's extent
/// seen from the eye is 0.8 and the retina's largest coordinate is f = 1),
/// so frame units are the model's units and `t` can be compared directly.
fn unit_scene(center: Vec3, radius: f32) -> Scene<2> {
    let mut scene = Scene::new(
        Camera::new(Vec3::ZERO, 1.0, 1, 1),
        Vec3::new(0.0, 0.0, -1.0),
    );
    scene
        .push(Sphere::new(center, radius, Material::matte(1.0)))
        .unwrap();
    scene
}

#[test]
fn centre_ray_hits_sphere_straight_ahead_at_distance_minus_radius() {
    let (d, hit) = centre_ray(&unit_scene(Vec3::new(0.0, 0.0, 0.6), 0.2), HitMode::Near);
    assert_eq!(d, Vec3::new(0.0, 0.0, 1.0), "1x1 retina: q = (0, 0, f)");
    let (index, t) = hit.expect("the centre ray hits");
    assert_eq!(index, 0);
    // t0 = (|C - E| - r) / |D| with |D| = f = 1.
    assert!((t - 0.4).abs() < 1e-6, "t = {t}, expected 0.4");
}

#[test]
fn far_mode_takes_the_far_intersection() {
    let (_, hit) = centre_ray(&unit_scene(Vec3::new(0.0, 0.0, 0.6), 0.2), HitMode::Far);
    let (_, t) = hit.unwrap();
    assert!((t - 0.8).abs() < 1e-6, "t = {t}, expected 0.8");
}

#[test]
fn eye_inside_a_sphere_sees_the_far_wall() {
    // The eye at the centre: t0 < 0, so the hit is t1 = r.
    let (_, hit) = centre_ray(&unit_scene(Vec3::ZERO, 0.75), HitMode::Near);
    let (_, t) = hit.unwrap();
    assert!((t - 0.75).abs() < 1e-6, "t = {t}, expected 0.75");
}

#[test]
fn sphere_behind_the_eye_is_not_hit() {
    let (_, hit) = centre_ray(&unit_scene(Vec3::new(0.0, 0.0, -0.6), 0.2), HitMode::Near);
    assert_eq!(hit, None);
}

#[test]
fn exact_tie_goes_to_the_sphere_listed_first() {
    let mut scene = unit_scene(Vec3::new(0.0, 0.0, 0.6), 0.2);
    let twin = scene.spheres[0];
    scene.push(twin).unwrap();
    for hit in [HitMode::Near, HitMode::Far] {
        let (index, _) = centre_ray(&scene, hit).1.unwrap();
        assert_eq!(index, 0, "{hit:?}");
    }
}
