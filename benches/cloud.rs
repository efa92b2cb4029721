//! The cloud scenes of the "million spheres" issue, seeded: `n` spheres
//! with centres uniform in a ball of radius 400 at the origin, equal radii
//! `r = 400 (0.3 / n)^(1/3)` (30% of the ball's volume), every third
//! sphere glossy (specular 0.7, shininess 5, the others matte), albedo 1;
//! a 1024 x 1024 image, eye (0, 0, -1200) looking along +z, 50 degrees
//! across, light toward (-1, -0.8, -0.45), A = 0.9, k = 0.5.
//!
//! [`scene`] builds it in memory (the criterion bench); [`write`] writes
//! it as a scene file with a `[[sphere_table]]` CSV (for `spherecast
//! bench` and `render`) and in the Embree peer's text format, the same
//! spheres to the last digit, so both renderers see one scene
//! (`cargo run --release --example cloud -- N DIR`).

use std::fmt::Write as _;
use std::io;
use std::path::{Path, PathBuf};

use spherecast::HostScene;
use spherecast_core::{Camera, Material, Sphere, Vec3};

/// The ball the centres fill.
pub const BALL: f32 = 400.0;

/// The image side.
pub const SIZE: u32 = 1024;

/// The default seed.
pub const SEED: u64 = 1;

/// splitmix64.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[-1, 1)`.
    fn signed(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// The radius of every sphere of an `n`-sphere cloud.
pub fn radius(n: usize) -> f32 {
    (f64::from(BALL) * (0.3 / n as f64).cbrt()) as f32
}

/// The focal length of a 50-degree view across `SIZE` pixels.
pub fn focal_length() -> f32 {
    (f64::from(SIZE) / 2.0 / 25f64.to_radians().tan()) as f32
}

/// The cloud's spheres, numbers rounded to 5 decimals as the files hold
/// them (so the in-memory scene is the written one).
pub fn spheres(n: usize, seed: u64) -> Vec<Sphere> {
    let mut rng = Rng(seed);
    let r = round5(radius(n));
    (0..n)
        .map(|k| {
            let c = loop {
                let c = [rng.signed(), rng.signed(), rng.signed()];
                if c.iter().map(|x| x * x).sum::<f64>() <= 1.0 {
                    break c.map(|x| round5((x * f64::from(BALL)) as f32));
                }
            };
            let material = if k % 3 == 0 {
                Material::glossy(1.0, 0.7, 5.0)
            } else {
                Material::glossy(1.0, 0.0, 5.0)
            };
            Sphere::new(Vec3::from_array(c), r, material)
        })
        .collect()
}

fn round5(x: f32) -> f32 {
    format!("{x:.5}").parse().unwrap_or(x)
}

/// The cloud of `n` spheres as a host scene.
pub fn scene(n: usize, seed: u64) -> HostScene {
    let camera = Camera::new(Vec3::new(0.0, 0.0, -1200.0), focal_length(), SIZE, SIZE);
    let mut scene = HostScene::new(camera, Vec3::new(-1.0, -0.8, -0.45));
    scene.spheres.0 = spheres(n, seed);
    scene
}

/// Writes `cloudN.toml` (with a `[[sphere_table]]`), `cloudN.csv` and the
/// Embree peer's `cloudN.txt` into `dir`; returns the TOML's path.
///
/// # Errors
/// When a file cannot be written.
pub fn write(n: usize, seed: u64, dir: &Path) -> io::Result<PathBuf> {
    std::fs::create_dir_all(dir)?;
    let spheres = spheres(n, seed);
    let f = focal_length();
    let (mut csv, mut txt) = (String::from("x,y,z,radius,specular\n"), String::new());
    let _ = write!(
        txt,
        "image {SIZE} {SIZE} 0.9 0.5\ncamera 0 0 -1200 {f:.4} 0 0\nlight -1 -0.8 -0.45\n"
    );
    for s in &spheres {
        let (c, r, sp) = (s.center, s.radius, s.material.specular);
        let _ = writeln!(csv, "{:.5},{:.5},{:.5},{r:.5},{sp}", c.x, c.y, c.z);
        let _ = writeln!(
            txt,
            "sphere {:.5} {:.5} {:.5} {r:.5} 1 {sp} 5",
            c.x, c.y, c.z
        );
    }
    let base = dir.join(format!("cloud{n}"));
    std::fs::write(base.with_extension("csv"), csv)?;
    std::fs::write(base.with_extension("txt"), txt)?;
    let toml = format!(
        "# {n} random spheres filling 30% of a ball (benches/cloud.rs, seed {seed})\n\
         [image]\nwidth = {SIZE}\nheight = {SIZE}\nambient = 0.9\nsurface_ambient = 0.5\n\n\
         [camera]\neye = [0.0, 0.0, -1200.0]\nfocal_length = {f:.4}\n\n\
         [light]\ndirection = [-1.0, -0.8, -0.45]\n\n\
         [[sphere_table]]\npath = \"cloud{n}.csv\"\nalbedo = 1.0\nshininess = 5.0\n"
    );
    let path = base.with_extension("toml");
    std::fs::write(&path, toml)?;
    Ok(path)
}
