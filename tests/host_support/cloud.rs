//! The cloud scenes of the "million spheres" benchmarks, seeded: `n`
//! spheres with centres uniform in a ball of radius 400 at the origin,
//! equal radii `400 (0.3 / n)^(1/3)` (30% of the ball's volume), every
//! third glossy (`specular 0.7, shininess 5`, the others matte), albedo 1;
//! a 1024 x 1024 image, the eye at `(0, 0, -1200)` looking along `+z`, 50
//! degrees across, light toward `(-1, -0.8, -0.45)`, `A = 0.9`, `k = 0.5`.
//!
//! The same recipe as the Embree peer's `cloud_table.py` (another random
//! generator, so other centres: the figures compare, not the pixels).
//! `cargo run --release -p spherecast-tests --example cloud -- N DIR` writes one as a scene
//! file with a `[[sphere_table]]` CSV, for `spherecast bench`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use proptest::test_runner::{RngAlgorithm, TestRng};
use rand::RngExt;
use spherecast::HostScene;
use spherecast_core::{Ambient, Camera, Material, Sphere, Vec3};

/// The cloud sizes benchmarked: `2^10`, `2^14`, `2^17` and `2^20`.
pub const SIZES: [usize; 4] = [1 << 10, 1 << 14, 1 << 17, 1 << 20];

/// The cloud of `n` spheres drawn with `seed`.
pub fn cloud(n: usize, seed: u8) -> HostScene {
    let mut rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]);
    let radius = 400.0 * (0.3 / n as f64).cbrt();
    let spheres = (0..n)
        .map(|i| {
            let p = loop {
                let p = [0; 3].map(|_| rng.random_range(-1.0..=1.0f64));
                if p.iter().map(|x| x * x).sum::<f64>() <= 1.0 {
                    break p;
                }
            };
            let material = if i % 3 == 0 {
                Material::glossy(1.0, 0.7, 5.0)
            } else {
                Material::matte(1.0)
            };
            let centre = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32) * 400.0;
            Sphere::new(centre, radius as f32, material)
        })
        .collect();
    let focal = 512.0 / 25f64.to_radians().tan();
    let camera = Camera::new(Vec3::new(0.0, 0.0, -1200.0), focal as f32, 1024, 1024);
    let mut scene = HostScene::with_spheres(camera, Vec3::new(-1.0, -0.8, -0.45), spheres);
    scene.ambient = Ambient {
        ambient: 0.9,
        surface_ambient: 0.5,
    };
    scene
}

/// `scene` seen from the centre of its cloud: the eye at the origin, the
/// same view. About half the spheres are behind the eye, and the eye
/// plane cuts a slab of them (what a fly-through of a molecule or a
/// particle cloud looks like).
pub fn inside(mut scene: HostScene) -> HostScene {
    scene.camera.eye = Vec3::ZERO;
    scene
}

/// The eye's distance of [`far`]: ten times the cloud's own.
pub const FAR: f32 = 12_000.0;

/// `scene` seen from ten times as far through the same lens: the cloud
/// spans about 73 pixels and, at `2^20`, a sphere half a pixel (the
/// overview of a large particle set, and the view where a tile's list is
/// longest).
pub fn far(mut scene: HostScene) -> HostScene {
    scene.camera.eye = Vec3::new(0.0, 0.0, -FAR);
    scene
}

/// Writes `scene` into `dir` as `cloudN.toml` (`cloudN-inside.toml` with
/// the eye at the origin, `cloudN-far.toml` with the eye of [`far`]) with
/// its spheres in `cloudN.csv` (a `[[sphere_table]]`); returns the scene
/// file's path.
///
/// # Errors
/// When a file cannot be written.
pub fn write(scene: &HostScene, dir: &Path) -> std::io::Result<PathBuf> {
    std::fs::create_dir_all(dir)?;
    let n = scene.spheres.len();
    let mut csv = String::from("x,y,z,radius,specular,shininess\n");
    for s in &scene.spheres {
        let c = s.center;
        let m = s.material;
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{}",
            c.x, c.y, c.z, s.radius, m.specular, m.shininess
        );
    }
    std::fs::write(dir.join(format!("cloud{n}.csv")), csv)?;
    let cam = &scene.camera;
    let l = scene.light;
    let toml = format!(
        "# {n} random spheres filling 30% of a ball (spherecast's benches/cloud recipe)\n\
         [image]\nwidth = {}\nheight = {}\nambient = {}\nsurface_ambient = {}\n\n\
         [camera]\neye = [{}, {}, {}]\nfocal_length = {}\n\n\
         [light]\ndirection = [{}, {}, {}]\n\n\
         [[sphere_table]]\npath = \"cloud{n}.csv\"\nalbedo = 1.0\n",
        cam.width,
        cam.height,
        scene.ambient.ambient,
        scene.ambient.surface_ambient,
        cam.eye.x,
        cam.eye.y,
        cam.eye.z,
        cam.focal_length,
        l.x,
        l.y,
        l.z,
    );
    let stem = if cam.eye == Vec3::ZERO {
        format!("cloud{n}-inside")
    } else if cam.eye == Vec3::new(0.0, 0.0, -FAR) {
        format!("cloud{n}-far")
    } else {
        format!("cloud{n}")
    };
    let path = dir.join(format!("{stem}.toml"));
    std::fs::write(&path, toml)?;
    Ok(path)
}
