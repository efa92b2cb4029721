//! The scenes the firmware renders and the checksum it prints, in one file
//! that both the firmware (`mod scenes`) and the host test
//! (`tests/firmware.rs`, through `#[path]`) compile, so that the two sides
//! cannot drift apart. `no_std`-clean: only `core` and `spherecast-core`.

use spherecast_core::{HitMode, Material, Rgb, Scene, Sphere, Vec3, figure};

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

/// Names of the cases, in the order the firmware renders them.
pub const NAMES: [&str; 4] = ["fig1", "fig8", "fig8-far", "shadows"];

/// The case called `NAMES[index]`, built on demand: holding all of them at
/// once would cost the microbit 2 KiB of stack.
pub fn case(index: usize) -> Option<Case> {
    let (scene, hit) = match *NAMES.get(index)? {
        "fig1" => (at_side(figure(1)), HitMode::Near),
        "fig8" => (at_side(figure(8)), HitMode::Near),
        "fig8-far" => (at_side(figure(8)), HitMode::Far),
        _ => (shadows(), HitMode::Near),
    };
    Some(Case {
        name: NAMES[index],
        scene,
        hit,
    })
}

/// The colour twin of a scene: its spheres tinted from a palette, a dark
/// blue background. What the colour (RGB565) runs render.
pub fn tint(scene: &mut Scene<CAPACITY>) {
    const PALETTE: [Rgb; 4] = [
        Rgb::new(0.9, 0.3, 0.1),
        Rgb::new(0.2, 0.5, 0.95),
        Rgb::new(0.3, 0.8, 0.35),
        Rgb::new(0.95, 0.7, 0.2),
    ];
    for (k, sphere) in scene.spheres.iter_mut().enumerate() {
        sphere.material.color = PALETTE[k % PALETTE.len()];
    }
    scene.background = Some(Rgb::new(0.05, 0.08, 0.25));
}

/// The minimal program's scene: fig 8 at `SIDE` x `SIDE`, in colour (seen
/// in the report's `far` look, which lights it).
pub fn minimal() -> Option<Scene<CAPACITY>> {
    let mut scene = at_side(figure(8));
    tint(&mut scene);
    Some(scene)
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

/// Six balls of different gloss resting on a large matte ball (a floor
/// seen from slightly above), lit from the upper left and a little from
/// behind the eye: every ball casts a shadow on the floor, and the small
/// ball right of the left one lies mostly in its shadow.
fn shadows() -> Scene<CAPACITY> {
    let mut camera = spherecast_core::Camera::new(Vec3::new(0.0, -40.0, -60.0), 260.0, SIDE, SIDE);
    camera.tilt(-20.0);
    // y points down: the light is up (-y), to the left (-x), a little
    // behind the eye (-z).
    let mut scene = Scene::new(camera, Vec3::new(-1.0, -1.5, -0.3));
    // The floor first (its top at y = 20), then the balls on it.
    let (at, matte, glossy) = (Vec3::new, Material::matte, Material::glossy);
    let spheres = [
        (at(0.0, 2020.0, 150.0), 2000.0, matte(1.0)),
        (at(-40.0, 5.0, 150.0), 15.0, glossy(2.0, 0.4, 30.0)),
        (at(-17.0, 14.0, 152.0), 6.0, matte(1.8)),
        (at(5.0, 0.0, 175.0), 20.0, glossy(1.8, 0.3, 8.0)),
        (at(38.0, 10.0, 135.0), 10.0, glossy(2.2, 0.6, 60.0)),
        (at(22.0, 12.0, 108.0), 8.0, matte(1.6)),
        (at(5.0, 10.0, 95.0), 10.0, glossy(1.5, 0.5, 4.0)),
    ];
    for (center, radius, material) in spheres {
        scene
            .push(Sphere::new(center, radius, material))
            .expect("seven valid spheres fit a capacity of 16");
    }
    scene
}

/// 32-bit FNV-1a, the checksum of a render's pixels, row after row: of its
/// 8-bit pixels, of its 16-bit pixels (little-endian bytes), or of the
/// bits of its linear `f32` brightness (little-endian bytes of
/// `f32::to_bits`), which catches differences that toning rounds away.
#[derive(Clone, Copy)]
pub struct Fnv1a(pub u32);

impl Default for Fnv1a {
    /// The empty checksum.
    fn default() -> Self {
        Self::new()
    }
}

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

    /// Adds the bits of `values` to the checksum.
    pub fn add_f32(&mut self, values: &[f32]) {
        for v in values {
            self.add(&v.to_bits().to_le_bytes());
        }
    }

    /// Adds 16-bit pixels to the checksum.
    pub fn add_u16(&mut self, values: &[u16]) {
        for v in values {
            self.add(&v.to_le_bytes());
        }
    }
}
