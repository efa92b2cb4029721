//! The scenes the firmware renders and the checksum it prints, in one file
//! that both the firmware (`mod scenes`) and the host test
//! (`tests/firmware.rs`, through `#[path]`) compile, so that the two sides
//! cannot drift apart. `no_std`-clean: only `core` and `spherecast-core`.

use spherecast_core::{HitMode, Material, Scene, Sphere, Vec3, figure};

/// Sphere capacity of every scene: the size the issue asks to fit in the
/// microbit's RAM.
pub const CAPACITY: usize = 16;

/// Width and height of every render: a common 240 x 240 display.
pub const SIDE: u32 = 240;

/// One scene to render.
pub struct Case {
    /// Name printed by the firmware and looked up by the host test.
    pub name: &'static str,
    /// The scene, already at `SIDE` x `SIDE`.
    pub scene: Scene<CAPACITY>,
    /// Which intersection is shaded.
    pub hit: HitMode,
}

/// Number of cases, so that callers can size arrays.
pub const CASES: usize = 4;

/// The cases in the order the firmware prints them.
pub fn cases() -> [Case; CASES] {
    [
        Case {
            name: "fig1",
            scene: at_side(figure(1)),
            hit: HitMode::Near,
        },
        Case {
            name: "fig8",
            scene: at_side(figure(8)),
            hit: HitMode::Near,
        },
        Case {
            name: "fig8-far",
            scene: at_side(figure(8)),
            hit: HitMode::Far,
        },
        Case {
            name: "shadows",
            scene: shadows(),
            hit: HitMode::Near,
        },
    ]
}

/// A report figure (200 x 200) re-framed for `SIDE` x `SIDE`: the focal
/// length scales with the image so the view angle stays the same.
fn at_side(scene: Option<Scene<CAPACITY>>) -> Scene<CAPACITY> {
    let mut scene = scene.expect("the report's figures 1 and 8 exist");
    let camera = &mut scene.camera;
    camera.focal_length *= SIDE as f32 / camera.width as f32;
    camera.width = SIDE;
    camera.height = SIDE;
    scene
}

/// Five balls of different gloss resting on a large matte ball (a floor
/// seen from slightly above), lit from the upper left and a little from
/// behind the eye, so that every ball casts a shadow on the floor and two
/// of them shadow each other.
fn shadows() -> Scene<CAPACITY> {
    let mut camera = spherecast_core::Camera::new(Vec3::new(0.0, -40.0, -60.0), 260.0, SIDE, SIDE);
    camera.tilt(-20.0);
    // y points down: the light is up (-y), to the left (-x), behind (-z).
    let mut scene = Scene::new(camera, Vec3::new(-1.0, -2.0, -0.7));
    // The floor first, then the balls on it.
    let spheres = [
        (Vec3::new(0.0, 2020.0, 150.0), 2000.0, Material::matte(1.0)),
        (
            Vec3::new(-35.0, 5.0, 140.0),
            15.0,
            Material::glossy(1.2, 0.6, 30.0),
        ),
        (
            Vec3::new(0.0, 0.0, 170.0),
            20.0,
            Material::glossy(1.0, 0.3, 8.0),
        ),
        (
            Vec3::new(30.0, 10.0, 125.0),
            10.0,
            Material::glossy(1.5, 0.9, 100.0),
        ),
        (Vec3::new(12.0, 12.0, 110.0), 8.0, Material::matte(1.3)),
        (
            Vec3::new(-10.0, 8.0, 120.0),
            12.0,
            Material::glossy(0.8, 0.5, 3.0),
        ),
    ];
    for (center, radius, material) in spheres {
        scene
            .push(Sphere::new(center, radius, material))
            .expect("six valid spheres fit a capacity of 16");
    }
    scene
}

/// 32-bit FNV-1a, the checksum of a render's 8-bit pixels, row after row.
#[derive(Clone, Copy)]
pub struct Fnv1a(pub u32);

impl Fnv1a {
    /// The empty checksum.
    pub const fn new() -> Self {
        Self(0x811c_9dc5)
    }

    /// Adds `bytes` to the checksum.
    pub fn add(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u32::from(b)).wrapping_mul(0x0100_0193);
        }
    }
}
