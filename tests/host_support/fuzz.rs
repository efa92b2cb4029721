//! What the fuzz targets (`host/fuzz`) check, kept here so that the crash
//! inputs they find replay under a plain `cargo test`
//! (`tests/fuzz_regressions.rs`) through exactly the same code.
//!
//! Each function takes arbitrary bytes and panics when a promise of the
//! library is broken: a panic inside the library, a validated scene whose
//! rendering has a NaN, an infinity or a value outside the model's range,
//! an error message that is empty or longer than one line.

use spherecast_core::{
    Error, Frame, HitMode, Kernel, Material, Scene, SceneOf, Sphere, Tone, Vec3,
};

/// Largest image the fuzz targets render: validation is checked at the
/// scene's own size, rendering at most this size so a run stays fast.
pub const MAX_RENDER: u32 = 24;

/// Sphere capacity of the kernel target's scenes: above the SIMD kernel's
/// few-sphere paths (8), small enough that a full scene and
/// [`Error::TooManySpheres`] are reached often.
pub const KERNEL_CAPACITY: usize = 12;

/// Reads numbers from fuzz bytes; past the end it reads zeros.
struct Reader<'a> {
    data: &'a [u8],
    /// Numbers are one byte each (`i8 / 4`: small, valid-looking scenes)
    /// instead of four (any `f32` bit pattern, NaN and infinities included).
    compact: bool,
}

impl Reader<'_> {
    fn byte(&mut self) -> u8 {
        let (&b, rest) = self.data.split_first().unwrap_or((&0, &[]));
        self.data = rest;
        b
    }

    fn number(&mut self) -> f32 {
        if self.compact {
            f32::from(self.byte() as i8) / 4.0
        } else {
            f32::from_le_bytes([self.byte(), self.byte(), self.byte(), self.byte()])
        }
    }

    fn vec3(&mut self) -> Vec3 {
        Vec3::new(self.number(), self.number(), self.number())
    }

    fn is_empty(&self) -> bool {
        self.data.is_empty()
    }
}

fn one_line(e: &impl std::fmt::Display) {
    let message = e.to_string();
    assert!(
        !message.is_empty() && !message.contains('\n'),
        "error message must be one non-empty line: {message:?}"
    );
}

/// Renders a validated scene at (at most) [`MAX_RENDER`] pixels square with
/// both kernels and every render call, and checks every brightness: finite,
/// and either exactly `A` or within `[k*A, k*A + a]` of some sphere.
///
/// # Panics
/// When `Frame::new` rejects the scene or a check fails.
pub fn render_checked<S: AsRef<[Sphere]>>(scene: &SceneOf<S>, hit: HitMode) {
    // Through the host's frame: an inline Frame<N> for a small scene, a
    // FrameIn beyond.
    let mut scene: spherecast::HostScene = scene.map_spheres(<[_]>::to_vec);
    scene.camera.width = scene.camera.width.min(MAX_RENDER);
    scene.camera.height = scene.camera.height.min(MAX_RENDER);
    let frame = spherecast::HostFrame::new(&scene, hit).expect("a validated scene prepares");
    let (w, h) = (frame.width() as usize, frame.height() as usize);
    let a = scene.ambient.ambient;
    let floor = scene.ambient.surface_ambient * a;
    let allowed = |b: f32| {
        b == a
            || scene
                .spheres
                .iter()
                .any(|s| b >= floor && b <= floor + s.material.albedo)
    };
    let mut brightness = vec![0.0f32; w * h];
    let mut row = vec![0.0f32; w];
    let mut pixels = vec![0u8; w * h];
    let mut wide = vec![0u16; w * h];
    let mut row_u8 = vec![0u8; w];
    for kernel in Kernel::ALL {
        frame.render(kernel, &mut brightness).expect("right size");
        for (k, &b) in brightness.iter().enumerate() {
            assert!(
                b.is_finite() && allowed(b),
                "{kernel:?} pixel ({}, {}) = {b:?} (A = {a:?}, k*A = {floor:?})",
                k % w,
                k / w
            );
        }
        for j in 0..h as u32 {
            frame.render_row(kernel, j, &mut row).expect("row in range");
            assert_eq!(row, brightness[j as usize * w..][..w], "{kernel:?} row {j}");
            frame
                .render_row_u8(kernel, j, &mut row_u8)
                .expect("row in range");
        }
        for tone in [Tone::Bound, Tone::Normalize] {
            frame
                .render_u8(kernel, tone, &mut pixels)
                .expect("right size");
            frame
                .render_u16(kernel, tone, &mut wide)
                .expect("right size");
        }
        // Wrong sizes and rows are errors, never panics.
        let e = frame.render(kernel, &mut brightness[1..]).unwrap_err();
        one_line(&e);
        let e = frame.render_row(kernel, h as u32, &mut row).unwrap_err();
        one_line(&e);
    }
}

/// The kernel target: a scene decoded from `data` goes through
/// `Scene::push` and `Frame::new`, whatever its numbers; when it is valid
/// it must render (see [`render_checked`]).
///
/// Layout: a flag byte (bit 0: far hit mode, bit 1: compact one-byte
/// numbers), width and height bytes, then eye, focal length, pan, tilt,
/// light, ambient and surface ambient, then spheres (centre, radius,
/// albedo, specular, shininess) while bytes remain.
///
/// # Panics
/// When a promise is broken (see the module docs).
pub fn kernel(data: &[u8]) {
    let flags = data.first().copied().unwrap_or(0);
    let mut r = Reader {
        data: data.get(1..).unwrap_or(&[]),
        compact: flags & 2 != 0,
    };
    let hit = if flags & 1 != 0 {
        HitMode::Far
    } else {
        HitMode::Near
    };
    let (width, height) = (u32::from(r.byte() % 40), u32::from(r.byte() % 40));
    let mut scene: Scene<KERNEL_CAPACITY> = Scene::new(
        spherecast_core::Camera::new(Vec3::ZERO, 1.0, width, height),
        Vec3::ZERO,
    );
    scene.camera.eye = r.vec3();
    scene.camera.focal_length = r.number();
    scene.camera.pan = r.number();
    scene.camera.tilt = r.number();
    scene.light = r.vec3();
    scene.ambient.ambient = r.number();
    scene.ambient.surface_ambient = r.number();
    while !r.is_empty() {
        let sphere = Sphere::new(
            r.vec3(),
            r.number(),
            Material::glossy(r.number(), r.number(), r.number()),
        );
        let full = scene.spheres.is_full();
        let alone = sphere.validate(scene.spheres.len());
        match scene.push(sphere) {
            Ok(()) => assert!(alone.is_ok() && !full, "push accepted {sphere:?}"),
            Err(e) => {
                one_line(&e);
                match e {
                    Error::TooManySpheres { .. } => assert!(full && alone.is_ok()),
                    _ => assert_eq!(Err(e), alone, "push and validate disagree"),
                }
            }
        }
    }
    match Frame::new(&scene, hit) {
        Ok(_) => {
            assert_eq!(scene.validate(), Ok(()));
            render_checked(&scene, hit);
        }
        Err(e) => {
            one_line(&e);
            assert_eq!(scene.validate(), Err(e), "Frame::new and validate disagree");
        }
    }
}

/// The scene-file target: any bytes go through the host's scene-file
/// parser. A rejection must be a one-line error; an accepted scene must
/// render (see [`render_checked`]) and write back to text that parses to
/// the same scene.
///
/// # Panics
/// When a promise is broken (see the module docs).
pub fn scene_file(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match spherecast::scene_file::parse(text, "fuzz.toml") {
        Err(e) => one_line(&e),
        Ok(scene) => {
            let again =
                spherecast::scene_file::parse(&spherecast::scene_file::to_toml(&scene), "again")
                    .expect("written scene parses");
            assert_eq!(again, scene, "scene file round trip");
            render_checked(&scene, HitMode::Near);
        }
    }
}
