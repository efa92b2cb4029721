//! The hit parameter `t` itself, which the public API does not expose.

use glam::Vec3;

use super::hit::RowTerms;
use super::ray::{Rays, Sample};
use super::trace;
use crate::prepared::Prepared;
use crate::{Camera, HitMode, Material, Scene, Sphere};

/// The centre ray of a 1x1 image: its direction, and the sphere and `t` it
/// hits, through the kernels' own search.
fn centre_ray(scene: &Scene<2>, hit: HitMode) -> (Vec3, Option<(usize, f32)>) {
    let pre = Prepared::new(scene, hit).unwrap();
    let q = Rays::new(&pre, 0, Sample::CENTRE).at::<f32>(0);
    let d = Vec3::new(q.x, q.y, q.z);
    let every = pre
        .spheres
        .iter()
        .enumerate()
        .map(|(k, ball)| (k, ball, RowTerms::new(ball, q.y, q.z)));
    let (index, t, _) = trace::nearest(&pre, q, q.dot(q), 1.0 / q.dot(q), every);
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

/// `sign_of_mv` says `m.v < 0` exactly where `m.v`, as computed through
/// the unit vector toward the eye, is below zero: over random rays and
/// normals, many of them within a few ulps of perpendicular (where the
/// sign of `m.q` alone goes wrong), and both signs.
#[test]
fn sign_of_mv_agrees_with_the_computed_m_dot_v() {
    use super::lanes::V3;
    use crate::shade::toward_eye;
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut unit = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
    };
    let (mut shortcut, mut by_sign_alone_wrong) = (0, 0);
    for k in 0..200_000 {
        // A retina point as the frame scales it: every coordinate at most
        // 1, q.z (the focal length) positive.
        let q = Vec3::new(unit(), unit(), unit().abs().max(1e-3));
        let n = Vec3::new(unit(), unit(), unit()).normalize_or(Vec3::X);
        // Most normals nearly perpendicular to q, off by a few ulps or more.
        let tilt = [0.0, 1e-9, 1e-8, 1e-7, 1e-6, 1e-3][k % 6] * if k % 12 < 6 { 1.0 } else { -1.0 };
        let qn = q.normalize();
        let m = (n - qn * n.dot(qn) + qn * tilt).normalize_or(Vec3::Y);
        let (mq, qq) = (
            V3::<f32> {
                x: m.x,
                y: m.y,
                z: m.z,
            },
            V3::<f32> {
                x: q.x,
                y: q.y,
                z: q.z,
            },
        );
        let a2 = qq.dot(qq);
        let mv = mq.dot(toward_eye(qq, a2));
        let sign = trace::sign_of_mv(mq, qq, a2, true);
        assert_eq!(
            sign < 0.0,
            mv < 0.0,
            "m {m} q {q}: m.v {mv:e}, sign_of_mv {sign:e}"
        );
        let by_sign = -mq.dot(qq);
        shortcut += usize::from(sign == by_sign);
        by_sign_alone_wrong += usize::from((by_sign < 0.0) != (mv < 0.0));
    }
    // The test means something: most cases take the shortcut, and on
    // some the sign of m.q alone would have been wrong.
    assert!(shortcut > 50_000, "{shortcut} shortcuts");
    assert!(by_sign_alone_wrong > 0, "no case where the bound matters");
}
