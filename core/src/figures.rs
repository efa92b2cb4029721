//! The ten figures of the report the project started from, as scenes.

use glam::Vec3;

use crate::{Camera, Material, Scene, SceneOf, Sphere, SphereList};

/// Numbers of the report's figures, `1..=10`.
pub const FIGURES: core::ops::RangeInclusive<u32> = 1..=10;

/// The scene of the report's figure `number` (see MODEL.md's table), or
/// `None` when there is no such figure or `N` is 0.
///
/// ```
/// let fig3 = spherecast_core::figure::<4>(3).unwrap();
/// assert_eq!((fig3.camera.pan, fig3.camera.tilt), (15.0, -15.0));
/// ```
pub fn figure<const N: usize>(number: u32) -> Option<Scene<N>> {
    figure_in(number)
}

/// [`figure`] for a scene whose spheres live in any [`SphereList`] (a
/// host's growable list); `None` also when the list has no room.
pub fn figure_in<S: SphereList + Default>(number: u32) -> Option<SceneOf<S>> {
    let mut scene = match number {
        1..=6 => {
            let mut scene = SceneOf::<S>::new(
                Camera::new(Vec3::new(0.0, 0.0, -20.0), 20.0, 200, 200),
                Vec3::new(1.0, 5.0, 0.0),
            );
            let mut center = Vec3::new(100.0, 100.0, 200.0);
            if number >= 2 {
                center += Vec3::new(50.0, -50.0, 0.0);
            }
            scene
                .push(Sphere::new(center, 100.0, Material::matte(5.0)))
                .ok()?;
            scene
        }
        7..=10 => {
            let mut scene = SceneOf::<S>::new(
                Camera::new(Vec3::new(0.0, 0.0, -50.0), 50.0, 200, 200),
                Vec3::new(-1.0, 5.0, 10.0),
            );
            let material = if number == 7 {
                Material::matte(6.0)
            } else {
                Material::glossy(6.0, 0.7, 5.0)
            };
            scene
                .push(Sphere::new(Vec3::new(75.0, 75.0, 150.0), 100.0, material))
                .ok()?;
            scene
        }
        _ => return None,
    };
    let camera = &mut scene.camera;
    // Camera moves accumulate figure to figure, as in the report.
    if (3..=6).contains(&number) {
        camera.pan(15.0);
        camera.tilt(-15.0);
    }
    if (4..=6).contains(&number) {
        camera.track(Vec3::new(0.0, 0.0, 100.0));
    }
    if (5..=6).contains(&number) {
        camera.track(Vec3::new(150.0, -150.0, 0.0));
    }
    if number == 6 {
        camera.tilt(-50.0);
    }
    if number == 10 {
        camera.pan(20.0);
        camera.tilt(-30.0);
    }
    Some(scene)
}
