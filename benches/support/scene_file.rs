//! The benchmark scenes, read from MODEL.md's TOML scene format into core
//! types. A small reader of its own so that the benchmarks do not wait on
//! the host's scene-file module; every field of the format is accepted and
//! unknown keys are refused, as the format asks.

use std::path::Path;

use serde::Deserialize;
use spherecast::HostScene;
use spherecast_core::{Ambient, Camera, Material, Sphere, Vec3};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    image: Image,
    camera: CameraTable,
    light: Light,
    sphere: Vec<SphereTable>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Image {
    width: u32,
    height: u32,
    #[serde(default = "default_ambient")]
    ambient: f32,
    #[serde(default = "default_surface_ambient")]
    surface_ambient: f32,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraTable {
    eye: [f32; 3],
    focal_length: f32,
    #[serde(default)]
    pan: f32,
    #[serde(default)]
    tilt: f32,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Light {
    direction: [f32; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereTable {
    center: [f32; 3],
    radius: f32,
    albedo: f32,
    #[serde(default)]
    specular: f32,
    #[serde(default = "default_shininess")]
    shininess: f32,
}

fn default_ambient() -> f32 {
    0.9
}

fn default_surface_ambient() -> f32 {
    0.5
}

fn default_shininess() -> f32 {
    1.0
}

/// Reads the scene file at `path`, panicking with the reason if it is not
/// a valid scene (a benchmark has no better way to report it).
pub fn load(path: &Path) -> HostScene {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let file: File = toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut camera = Camera::new(
        Vec3::from(file.camera.eye),
        file.camera.focal_length,
        file.image.width,
        file.image.height,
    );
    camera.pan = file.camera.pan;
    camera.tilt = file.camera.tilt;
    let mut scene = HostScene::new(camera, Vec3::from(file.light.direction));
    scene.ambient = Ambient {
        ambient: file.image.ambient,
        surface_ambient: file.image.surface_ambient,
    };
    for s in file.sphere {
        let material = Material::glossy(s.albedo, s.specular, s.shininess);
        scene
            .push(Sphere::new(Vec3::from(s.center), s.radius, material))
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
    scene
}
