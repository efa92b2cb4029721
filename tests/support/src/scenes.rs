//! Random valid scenes for the property tests, shown as scene files: the
//! one scene generator of the workspace's tests.
//!
//! [`view_case`] makes ordinary scenes whose spheres are placed in the
//! field of view (so most pixels say something), with every position,
//! radius and angle on a coarse dyadic grid so that the tests can
//! translate, scale and pan them *exactly* in `f32`; [`crowd_case`] the
//! same with many small spheres; [`ordinary_case`] mixes the two.
//! [`off_grid_case`] moves and turns an ordinary scene by arbitrary
//! amounts, so its numbers are no longer on any grid (for comparisons that
//! need no exact transformation, such as scalar against SIMD).
//! [`extreme_case`] takes such a scene and applies a few [`Tweak`]s that
//! push it to the edges of what is valid (tiny and huge magnitudes, the
//! eye on or inside a sphere, the light along the view, extreme shininess
//! and brightness). [`seeded_runner`] runs any of them from a fixed seed.
//!
//! A failing case prints as the TOML scene file of MODEL.md ([`to_toml`],
//! the tests' one scene writer), so it can be read, and rendered with the
//! CLI, as it is. The generators are boxed: unboxed, the nested value trees
//! of their unions (each holding scenes inline) overflow a test thread's
//! stack in debug builds.

use std::fmt;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use spherecast_core::{
    Ambient, Camera, HitMode, MAX_BRIGHTNESS, Material, Rgb, Scene, Sphere, Vec3,
};

use crate::reference::rotation;

/// Sphere capacity of generated scenes.
pub const CAPACITY: usize = 48;

/// The scene type of the property tests.
pub type TestScene = Scene<CAPACITY>;

/// Positions and radii of [`view_case`] scenes are multiples of this.
pub const GRID: f32 = 1.0 / 64.0;

/// Pan and tilt of [`view_case`] scenes are multiples of this (degrees).
pub const ANGLE_GRID: f32 = 1.0 / 16.0;

/// A generated scene and the hit mode to render it with.
#[derive(Clone, PartialEq)]
pub struct Case {
    /// The scene.
    pub scene: TestScene,
    /// The hit mode.
    pub hit: HitMode,
}

impl fmt::Debug for Case {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "# hit mode: {:?}", self.hit)?;
        f.write_str(&to_toml(&self.scene))
    }
}

/// The scene as MODEL.md's TOML, every field written and every number
/// written so that it reads back to the same bits: the same text as the
/// host's `spherecast::scene_file::to_toml`, for any capacity `N`
/// (`tests/scene_files.rs` holds the two to that, and checks that the
/// host's parser reads this text back to the same scene).
pub fn to_toml<const N: usize>(scene: &Scene<N>) -> String {
    let c = &scene.camera;
    let mut out = format!(
        "[image]\nwidth = {}\nheight = {}\nambient = {}\nsurface_ambient = {}\n\n\
         [camera]\neye = {}\nfocal_length = {}\npan = {}\ntilt = {}\n\n\
         [light]\ndirection = {}\n",
        c.width,
        c.height,
        number(scene.ambient.ambient),
        number(scene.ambient.surface_ambient),
        vector(c.eye),
        number(c.focal_length),
        number(c.pan),
        number(c.tilt),
        vector(scene.light),
    );
    // The colour keys only where they differ from their defaults.
    let mut image_extra = String::new();
    if let Some(bg) = scene.background {
        image_extra += &format!("background = {}\n", rgb(bg));
    }
    if scene.samples != 1 {
        image_extra += &format!("samples = {}\n", scene.samples);
    }
    let at = out.find("\n\n[camera]").map_or(out.len(), |k| k + 1);
    out.insert_str(at, &image_extra);
    for s in &scene.spheres {
        let m = s.material;
        out += &format!(
            "\n[[sphere]]\ncenter = {}\nradius = {}\nalbedo = {}\nspecular = {}\nshininess = {}\n",
            vector(s.center),
            number(s.radius),
            number(m.albedo),
            number(m.specular),
            number(m.shininess)
        );
        if m.color != Rgb::WHITE {
            out += &format!("color = {}\n", rgb(m.color));
        }
    }
    out
}

fn rgb(c: Rgb) -> String {
    format!("[{}, {}, {}]", number(c.r), number(c.g), number(c.b))
}

/// `cases` with colour: every sphere a colour, the background a colour,
/// and 1 to 3 samples per pixel axis (colour channels in steps of 1/16,
/// so they print and read back exactly).
pub fn coloured(cases: BoxedStrategy<Case>) -> BoxedStrategy<Case> {
    let channel = || (0u8..=16).prop_map(|k| f32::from(k) / 16.0);
    let colour = move || (channel(), channel(), channel()).prop_map(|(r, g, b)| Rgb::new(r, g, b));
    (
        cases,
        proptest::collection::vec(colour(), CAPACITY),
        colour(),
        1u32..=3,
    )
        .prop_map(|(mut case, colours, bg, samples)| {
            for (s, c) in case.scene.spheres.iter_mut().zip(colours) {
                s.material.color = c;
            }
            case.scene.background = Some(bg);
            case.scene.samples = samples;
            case
        })
        .boxed()
}

/// An `f32` as a TOML float that reads back to the same bits: the
/// shortest form (`{:?}`) when the parser, which reads an `f64` and rounds
/// it to `f32`, gets the same value from it, else the exact value.
fn number(x: f32) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.into();
    }
    let short = format!("{x:?}");
    if short.parse::<f64>().map(|v| v as f32) == Ok(x) {
        short
    } else {
        format!("{:?}", f64::from(x))
    }
}

fn vector(v: Vec3) -> String {
    format!("[{}, {}, {}]", number(v.x), number(v.y), number(v.z))
}

/// Uniform numbers in `lo..hi`, drawn as one of `2^40` evenly spaced
/// steps, shrinking toward `lo`. (proptest's own float ranges trip a debug
/// assertion of its sampler once in some ten thousand draws.)
pub fn uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> + Clone {
    const STEPS: u64 = 1 << 40;
    (0..STEPS).prop_map(move |k| lo + (hi - lo) * (k as f64 / STEPS as f64))
}

fn uniform32(lo: f64, hi: f64) -> impl Strategy<Value = f32> + Clone {
    uniform(lo, hi).prop_map(|x| x as f32)
}

fn on_grid(x: f64, grid: f32) -> f32 {
    let g = f64::from(grid);
    ((x / g).round() * g) as f32
}

/// A sphere described in camera space, relative to the field of view.
#[derive(Clone, Copy, Debug)]
struct ViewSphere {
    /// Centre across the view, as a fraction of the half-image (`-1..1`
    /// is on the retina), and its depth.
    across: (f32, f32),
    depth: f32,
    /// Radius as a fraction of the half-image's width at that depth.
    size: f32,
    material: Material,
}

fn material() -> impl Strategy<Value = Material> {
    let albedo = prop_oneof![1 => Just(0.0f32), 6 => (1u32..=64).prop_map(|k| k as f32 / 8.0)];
    let specular = prop_oneof![
        3 => Just(0.0f32),
        1 => Just(1.0f32),
        3 => (1u32..16).prop_map(|k| k as f32 / 16.0),
    ];
    let shininess = prop_oneof![
        Just(1.0f32),
        Just(0.0f32),
        Just(0.5f32),
        (2u32..=64).prop_map(|k| k as f32),
        Just(1.0e4f32),
    ];
    (albedo, specular, shininess).prop_map(|(a, s, n)| Material::glossy(a, s, n))
}

fn view_sphere(largest: f32) -> impl Strategy<Value = ViewSphere> {
    let across = (uniform32(-1.2, 1.2), uniform32(-1.2, 1.2));
    // Mostly in front; now and then behind the eye.
    let depth = prop_oneof![6 => uniform32(2.0, 64.0), 1 => uniform32(-64.0, -1.0)];
    (
        across,
        depth,
        uniform32(0.02, f64::from(largest)),
        material(),
    )
        .prop_map(|(across, depth, size, material)| ViewSphere {
            across,
            depth,
            size,
            material,
        })
}

fn light() -> impl Strategy<Value = Vec3> {
    let int = -4i32..=4;
    let any = (int.clone(), int.clone(), int)
        .prop_filter("non-zero", |&(x, y, z)| (x, y, z) != (0, 0, 0))
        .prop_map(|(x, y, z)| Vec3::new(x as f32, y as f32, z as f32));
    // `Vec3::ZERO` here stands for "along the view", resolved once the
    // camera is known (see `view_case`).
    prop_oneof![5 => any, 1 => Just(Vec3::ZERO)]
}

fn ambient() -> impl Strategy<Value = Ambient> {
    let a = prop_oneof![
        Just(0.9f32),
        Just(0.0f32),
        (1u32..=32).prop_map(|k| k as f32 / 8.0)
    ];
    let k = prop_oneof![
        Just(0.5f32),
        Just(0.0f32),
        Just(1.0f32),
        (1u32..16).prop_map(|k| k as f32 / 16.0)
    ];
    (a, k).prop_map(|(ambient, surface_ambient)| Ambient {
        ambient,
        surface_ambient,
    })
}

fn size() -> impl Strategy<Value = u32> {
    prop_oneof![Just(1u32), Just(7), Just(8), Just(9), 1u32..=40]
}

/// Ordinary scenes: one to five spheres placed in (and now and then behind)
/// the field of view of a camera with random pan and tilt, some spheres
/// overlapping and sometimes two exactly coincident (a depth tie). Every
/// position and radius is a multiple of [`GRID`] below `2^11` in
/// magnitude and every angle a multiple of [`ANGLE_GRID`], so that adding a
/// multiple of `GRID` up to `2^17`, multiplying by a power of two, or
/// panning by 360 degrees is exact in `f32`.
pub fn view_case() -> BoxedStrategy<Case> {
    case_of(1..=5, 0.7).boxed()
}

/// Crowded scenes: 9 to 40 smaller spheres, many overlapping and casting
/// shadows on each other (enough for the SIMD kernel's sphere binning to
/// take its many-sphere paths), otherwise as [`view_case`].
pub fn crowd_case() -> BoxedStrategy<Case> {
    case_of(9..=40, 0.3).boxed()
}

fn case_of(count: std::ops::RangeInclusive<usize>, largest: f32) -> impl Strategy<Value = Case> {
    let camera = (
        (size(), size()),
        (4u32..=64).prop_map(|k| k as f32 / 16.0), // f / max(W, H)
        (-256i32..=256, -256i32..=256, -256i32..=256),
        (-5760i32..=5760, -1440i32..=1440),
    );
    let hit = prop_oneof![3 => Just(HitMode::Near), 1 => Just(HitMode::Far)];
    let coincident = proptest::option::weighted(0.15, (0usize..CAPACITY, material()));
    (
        camera,
        light(),
        ambient(),
        prop::collection::vec(view_sphere(largest), count),
        coincident,
        hit,
    )
        .prop_map(
            |(((w, h), focal, eye, angles), light, ambient, spheres, coincident, hit)| {
                let f = on_grid(f64::from(focal) * f64::from(w.max(h)), ANGLE_GRID);
                let mut camera = Camera::new(
                    Vec3::new(eye.0 as f32, eye.1 as f32, eye.2 as f32) / 4.0,
                    f,
                    w,
                    h,
                );
                camera.pan = angles.0 as f32 * ANGLE_GRID;
                camera.tilt = angles.1 as f32 * ANGLE_GRID;
                let r = rotation(f64::from(camera.pan), f64::from(camera.tilt));
                let light = if light == Vec3::ZERO {
                    let forward = r[2];
                    Vec3::new(forward[0] as f32, forward[1] as f32, forward[2] as f32)
                } else {
                    light
                };
                let mut scene = Scene::new(camera, light);
                scene.ambient = ambient;
                let half = (f64::from(w) / 2.0, f64::from(h) / 2.0);
                let f = f64::from(f);
                let eye = camera.eye.as_dvec3();
                for s in &spheres {
                    let z = f64::from(s.depth);
                    let cam = [
                        f64::from(s.across.0) * half.0 * z.abs() / f,
                        f64::from(s.across.1) * half.1 * z.abs() / f,
                        z,
                    ];
                    let world =
                        |k: usize| eye[k] + r[0][k] * cam[0] + r[1][k] * cam[1] + r[2][k] * cam[2];
                    let center = Vec3::new(
                        on_grid(world(0), GRID),
                        on_grid(world(1), GRID),
                        on_grid(world(2), GRID),
                    );
                    let radius =
                        on_grid(f64::from(s.size) * half.0.max(half.1) * z.abs() / f, GRID)
                            .max(GRID);
                    scene
                        .push(Sphere::new(center, radius, s.material))
                        .expect("generated sphere is valid");
                }
                if let Some((index, material)) = coincident {
                    let twin = scene.spheres[index % scene.spheres.len()];
                    let _ = scene.push(Sphere { material, ..twin });
                }
                Case { scene, hit }
            },
        )
}

/// Ordinary scenes: three [`view_case`]s to one [`crowd_case`].
pub fn ordinary_case() -> BoxedStrategy<Case> {
    prop_oneof![3 => view_case(), 1 => crowd_case()].boxed()
}

/// An [`ordinary_case`] moved by an arbitrary vector (each coordinate in
/// `-100..100`) and turned by arbitrary pan and tilt (each in `-40..40`
/// degrees): the same kind of picture, with numbers on no grid.
pub fn off_grid_case() -> BoxedStrategy<Case> {
    let shift = (
        uniform32(-100.0, 100.0),
        uniform32(-100.0, 100.0),
        uniform32(-100.0, 100.0),
    );
    let turn = (uniform32(-40.0, 40.0), uniform32(-40.0, 40.0));
    (ordinary_case(), shift, turn)
        .prop_map(|(mut case, (x, y, z), (pan, tilt))| {
            Tweak::Translate(Vec3::new(x, y, z)).apply(&mut case.scene);
            case.scene.camera.pan(pan);
            case.scene.camera.tilt(tilt);
            case
        })
        .prop_filter("scene must stay valid", |case| {
            case.scene.validate().is_ok()
        })
        .boxed()
}

/// A runner of `cases` cases drawn from a fixed `seed`: the same cases on
/// every run and machine, and no failure persistence files. A failure
/// still shrinks and prints the case.
pub fn seeded_runner(cases: u32, seed: u8) -> TestRunner {
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(
        config,
        TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]),
    )
}

/// One push of a scene toward the edge of the valid.
#[derive(Clone, Copy, Debug)]
pub enum Tweak {
    /// Multiply every position, radius and the eye by `2^exponent * mantissa`.
    Scale {
        /// Power of two.
        exponent: i32,
        /// In `[1, 10)`.
        mantissa: f32,
    },
    /// Move the eye and every sphere by this vector.
    Translate(Vec3),
    /// Put the eye on sphere `sphere`'s surface, along `toward` from its centre.
    EyeOnSphere {
        /// Index (modulo the number of spheres).
        sphere: usize,
        /// Direction from the centre.
        toward: Vec3,
    },
    /// Put the eye inside sphere `sphere`, at `depth` (0..1) of its radius.
    EyeInsideSphere {
        /// Index (modulo the number of spheres).
        sphere: usize,
        /// Fraction of the radius from the centre.
        depth: f32,
        /// Direction from the centre.
        toward: Vec3,
    },
    /// Light along the view axis (`sign` +1: from behind the eye).
    LightAlongView(f32),
    /// Light exactly from a sphere's centre toward the eye, or away.
    LightThroughSphere(usize, f32),
    /// Shininess of every sphere.
    Shininess(f32),
    /// Ambient `A` and every albedo.
    Brightness(f32, f32),
    /// Focal length.
    Focal(f32),
    /// Pan and tilt.
    Angles(f32, f32),
    /// Radius of one sphere.
    Radius(usize, f32),
    /// Image size.
    Size(u32, u32),
}

fn extreme_number() -> impl Strategy<Value = f32> {
    prop_oneof![
        Just(0.0f32),
        Just(f32::MIN_POSITIVE),
        Just(1.0e-45f32),
        Just(1.0e-30),
        Just(1.0e-6),
        Just(1.0),
        Just(1.0e6),
        Just(1.0e30),
        Just(1.0e38),
        Just(f32::MAX),
    ]
}

fn direction() -> impl Strategy<Value = Vec3> {
    (-3i32..=3, -3i32..=3, -3i32..=3)
        .prop_filter("non-zero", |&v| v != (0, 0, 0))
        .prop_map(|(x, y, z)| Vec3::new(x as f32, y as f32, z as f32).normalize())
}

fn tweak() -> impl Strategy<Value = Tweak> {
    let signed = || (extreme_number(), any::<bool>()).prop_map(|(x, neg)| if neg { -x } else { x });
    prop_oneof![
        (
            -140i32..=110,
            prop_oneof![
                Just(1.0f32),
                Just(1.5),
                Just(core::f32::consts::PI),
                Just(7.77)
            ]
        )
            .prop_map(|(exponent, mantissa)| Tweak::Scale { exponent, mantissa }),
        (signed(), signed(), signed()).prop_map(|(x, y, z)| Tweak::Translate(Vec3::new(x, y, z))),
        (0usize..CAPACITY, direction())
            .prop_map(|(sphere, toward)| Tweak::EyeOnSphere { sphere, toward }),
        (0usize..CAPACITY, uniform32(0.0, 1.0), direction()).prop_map(|(sphere, depth, toward)| {
            Tweak::EyeInsideSphere {
                sphere,
                depth,
                toward,
            }
        }),
        prop_oneof![Just(1.0f32), Just(-1.0)].prop_map(Tweak::LightAlongView),
        (0usize..CAPACITY, prop_oneof![Just(1.0f32), Just(-1.0)])
            .prop_map(|(i, sign)| Tweak::LightThroughSphere(i, sign)),
        extreme_number().prop_map(Tweak::Shininess),
        (
            prop_oneof![Just(0.0f32), Just(1.0e-30), Just(MAX_BRIGHTNESS)],
            prop_oneof![Just(0.0f32), Just(1.0e-30), Just(MAX_BRIGHTNESS)]
        )
            .prop_map(|(a, albedo)| Tweak::Brightness(a, albedo)),
        extreme_number().prop_map(Tweak::Focal),
        (signed(), signed()).prop_map(|(p, t)| Tweak::Angles(p, t)),
        (0usize..CAPACITY, extreme_number()).prop_map(|(i, r)| Tweak::Radius(i, r)),
        (
            prop_oneof![Just(1u32), Just(3), Just(7), Just(9), Just(48)],
            prop_oneof![Just(1u32), Just(2), Just(3), Just(7), Just(48)]
        )
            .prop_map(|(w, h)| Tweak::Size(w, h)),
    ]
}

impl Tweak {
    /// Applies the tweak (the result may be invalid; callers filter).
    pub fn apply(self, scene: &mut TestScene) {
        let n = scene.spheres.len();
        match self {
            Tweak::Scale { exponent, mantissa } => {
                let k = 2.0f64.powi(exponent) * f64::from(mantissa);
                let by = |x: f32| (f64::from(x) * k) as f32;
                scene.camera.eye = Vec3::new(
                    by(scene.camera.eye.x),
                    by(scene.camera.eye.y),
                    by(scene.camera.eye.z),
                );
                for s in &mut scene.spheres {
                    s.center = Vec3::new(by(s.center.x), by(s.center.y), by(s.center.z));
                    s.radius = by(s.radius);
                }
            }
            Tweak::Translate(v) => {
                scene.camera.eye += v;
                for s in &mut scene.spheres {
                    s.center += v;
                }
            }
            Tweak::EyeOnSphere { sphere, toward } => {
                let s = scene.spheres[sphere % n];
                scene.camera.eye = s.center + toward * s.radius;
            }
            Tweak::EyeInsideSphere {
                sphere,
                depth,
                toward,
            } => {
                let s = scene.spheres[sphere % n];
                scene.camera.eye = s.center + toward * (s.radius * depth);
            }
            Tweak::LightAlongView(sign) => {
                let r = rotation(f64::from(scene.camera.pan), f64::from(scene.camera.tilt));
                let forward = Vec3::new(r[2][0] as f32, r[2][1] as f32, r[2][2] as f32);
                scene.light = forward * -sign;
            }
            Tweak::LightThroughSphere(i, sign) => {
                scene.light = (scene.camera.eye - scene.spheres[i % n].center) * sign;
            }
            Tweak::Shininess(x) => scene
                .spheres
                .iter_mut()
                .for_each(|s| s.material.shininess = x),
            Tweak::Brightness(a, albedo) => {
                scene.ambient.ambient = a;
                scene
                    .spheres
                    .iter_mut()
                    .for_each(|s| s.material.albedo = albedo);
            }
            Tweak::Focal(f) => scene.camera.focal_length = f,
            Tweak::Angles(p, t) => {
                scene.camera.pan = p;
                scene.camera.tilt = t;
            }
            Tweak::Radius(i, r) => scene.spheres[i % n].radius = r,
            Tweak::Size(w, h) => {
                scene.camera.width = w;
                scene.camera.height = h;
            }
        }
    }
}

/// Extreme but valid scenes: an [`ordinary_case`] with one to
/// four [`Tweak`]s applied, kept only when it still passes validation.
pub fn extreme_case() -> BoxedStrategy<Case> {
    let base = ordinary_case();
    (base, prop::collection::vec(tweak(), 1..=4))
        .prop_map(|(mut case, tweaks)| {
            for t in tweaks {
                t.apply(&mut case.scene);
            }
            case
        })
        .prop_filter("scene must stay valid", |case| {
            case.scene.validate().is_ok()
        })
        .boxed()
}
