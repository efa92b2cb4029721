//! An independent `f64` reading of MODEL.md that also knows, for every
//! pixel, whether its exact answer lies close to a discontinuity.
//!
//! The kernels compute in `f32`. Away from the picture's discontinuities
//! their brightness is a smooth function of the scene and differs from the
//! exact one by a few rounding errors; at a discontinuity (a silhouette, a
//! shadow edge, the terminator `m.l = 0`, the cut-off `Cgl = 0` of the gloss
//! term, the line where two spheres are at the same depth, the eye on a
//! surface) a rounding error can flip the pixel to the other side. So the
//! reference computes, next to each quantity the model branches on, a bound
//! `sigma` on the error a correct `f32` kernel can make in it, and calls
//! the pixel an **edge** pixel when a branch is within `sigma` of flipping.
//!
//! How `sigma` is bounded. All lengths are divided by the scene's extent
//! (as [`Frame::new`](spherecast_core::Frame::new) does), so every
//! position is at most 1. A correct kernel rounds each input once and then
//! evaluates each quantity with a handful of operations, each off by at
//! most `u = 2^-24` relative: a dot product of vectors of length `m` is off
//! by about `3 u m^2`, `b^2 - a2*c` by about `17 u m^2` counting the
//! rounded ray direction and centre. The reference charges `K u` per unit
//! of magnitude, `K = 16` ([`K`]), and four times that for the
//! discriminant: a margin of about 4x over that first-order count. When
//! the test perturbs the scene itself (an inexact translation, a pan that
//! rounds), [`Slack`] adds the size of the perturbation to the same bounds.
//!
//! The result for each pixel is an [`Expect`]: the exact background, a hit
//! on one sphere with an interval for its brightness, or an edge pixel with
//! the set of outcomes it may show (each one within `[k*A, k*A + a]` of a
//! candidate sphere, or `A`).

use spherecast_core::{HitMode, SceneOf, Sphere, ToneMap};

/// Unit roundoff of `f32`.
pub const EPS: f64 = f32::EPSILON as f64 / 2.0;

/// Safety factor on first-order rounding bounds (see the module docs).
pub const K: f64 = 16.0;

/// Absolute error allowed in `Cgl^n`: the SIMD kernel's polynomial `pow`
/// is within `1.8e-7` of `libm::powf` (measured in core's own tests).
pub const POW_ERROR: f64 = 2e-6;

/// Spheres smaller than this, relative to the scene's extent, are not
/// drawn (spherecast-core's documented limit of `f32`: `2^-40`).
pub const MIN_RELATIVE_RADIUS: f64 = 1.0 / (1u64 << 40) as f64;

type V = [f64; 3];

fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn mul(a: V, k: f64) -> V {
    [a[0] * k, a[1] * k, a[2] * k]
}
fn len(a: V) -> f64 {
    dot(a, a).sqrt()
}
fn v64(v: spherecast_core::Vec3) -> V {
    [f64::from(v.x), f64::from(v.y), f64::from(v.z)]
}

/// MODEL.md's camera rotation `R = Ry(pan) * Rx(tilt)` in `f64`, as its
/// three columns (right, down, forward).
pub fn rotation(pan_degrees: f64, tilt_degrees: f64) -> [V; 3] {
    let (sp, cp) = (pan_degrees % 360.0).to_radians().sin_cos();
    let (st, ct) = (tilt_degrees % 360.0).to_radians().sin_cos();
    [
        [cp, 0.0, -sp],
        [st * sp, ct, st * cp],
        [ct * sp, -st, ct * cp],
    ]
}

fn pow2_at_least(x: f64) -> f64 {
    let p = 2.0f64.powi(x.log2().ceil() as i32);
    // Guard the rounding of log2 at exact powers of two and just above.
    if p < x {
        p * 2.0
    } else if p / 2.0 >= x {
        p / 2.0
    } else {
        p
    }
}

/// Extra uncertainty when the rendered scene is a perturbed copy of the
/// reference's scene.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Slack {
    /// Relative error of ray directions (radians), e.g. from a pan that
    /// rounds.
    pub relative: f64,
    /// Absolute error of positions and radii, in world units, e.g. from an
    /// inexact translation.
    pub absolute: f64,
}

/// What a pixel may show.
#[derive(Clone, Debug, PartialEq)]
pub enum Expect {
    /// The ray clearly misses everything: exactly `A`.
    Background,
    /// The ray clearly hits sphere `sphere` (scene index) and nothing
    /// decides the shading within rounding: brightness in `lo..=hi`.
    Hit {
        /// Scene index of the sphere.
        sphere: usize,
        /// Lowest brightness a correct kernel may give.
        lo: f64,
        /// Highest.
        hi: f64,
    },
    /// Near a discontinuity: `A` (when `background`) or a value in
    /// `[k*A, k*A + a]` of one of `spheres`.
    Edge {
        /// Whether a miss is possible.
        background: bool,
        /// Scene indices of the spheres that may be shown.
        spheres: Vec<usize>,
    },
}

#[derive(Clone, Copy, Debug)]
struct RefSphere {
    index: usize,
    oc: V,
    r: f64,
    albedo: f64,
    specular: f64,
    shininess: f64,
    /// The channel's colour `c_x` (1 for a grey scene).
    color: f64,
}

/// A scene prepared for the reference.
#[derive(Clone, Debug)]
pub struct Reference {
    width: u32,
    height: u32,
    hit: HitMode,
    rot: [V; 3],
    focal: f64,
    light: V,
    spheres: Vec<RefSphere>,
    background: f32,
    floor: f32,
    /// `c_x * k * A` of each scene sphere, as the kernels round it.
    floors: Vec<f32>,
    albedo: Vec<f32>,
    rel: f64,
    abs: f64,
}

/// What [`Reference::check_levels`] found on an image that passed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LevelReport {
    /// Pixels checked.
    pub pixels: usize,
    /// Edge pixels: near a discontinuity, checked against ranges only.
    pub edges: usize,
    /// The widest brightness interval of a decided hit, in levels: how
    /// much the reference itself leaves open.
    pub widest: f64,
    /// The farthest a decided hit's level lay outside its interval, in
    /// levels (0 when every one was inside).
    pub worst: f64,
    /// Decided hits whose interval is wider than [`LOOSE_LEVELS`]: pixels
    /// where the reference itself says little (a ray that nearly grazes
    /// its sphere, or the highlight of a high shininess, where the bound
    /// on the normal's error, raised to the power `n`, spans several
    /// levels).
    pub loose: usize,
}

/// An interval wider than this many levels makes a pixel
/// [`LevelReport::loose`].
pub const LOOSE_LEVELS: f64 = 1.0;

/// A candidate sphere along one ray.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    k: usize,
    /// Certainly hit (some root is clearly in front).
    certain: bool,
    t: f64,
    lo: f64,
    hi: f64,
    sigma: f64,
    /// Whether the hit point is known (no root near 0).
    point_ok: bool,
}

impl Reference {
    /// Prepares `scene` (which must be valid) for hit mode `hit`: the
    /// grey model (every colour taken as white, the background as `A`).
    pub fn new<S: AsRef<[Sphere]>>(scene: &SceneOf<S>, hit: HitMode, slack: Slack) -> Self {
        Self::build(scene, hit, slack, None)
    }

    /// Prepares channel `x` (0 red, 1 green, 2 blue) of a colour scene: the
    /// model's `B_x = c_x (k A + a (1 - s) m.l) + a s spec`, background `g_x`.
    pub fn channel<S: AsRef<[Sphere]>>(
        scene: &SceneOf<S>,
        hit: HitMode,
        slack: Slack,
        x: usize,
    ) -> Self {
        Self::build(scene, hit, slack, Some(x))
    }

    fn build<S: AsRef<[Sphere]>>(
        scene: &SceneOf<S>,
        hit: HitMode,
        slack: Slack,
        channel: Option<usize>,
    ) -> Self {
        let pick = |c: spherecast_core::Rgb| channel.map_or(1.0, |x| c.to_array()[x]);
        let cam = &scene.camera;
        let eye = v64(cam.eye);
        let extent = scene
            .spheres()
            .iter()
            .map(|s| len(add(v64(s.center), mul(eye, -1.0))) + f64::from(s.radius))
            .fold(f64::MIN_POSITIVE, f64::max);
        let scale = pow2_at_least(extent);
        let spheres = scene
            .spheres()
            .iter()
            .enumerate()
            .filter(|(_, s)| f64::from(s.radius) / scale >= MIN_RELATIVE_RADIUS)
            .map(|(index, s)| RefSphere {
                index,
                oc: mul(add(eye, mul(v64(s.center), -1.0)), 1.0 / scale),
                r: f64::from(s.radius) / scale,
                albedo: f64::from(s.material.albedo),
                specular: f64::from(s.material.specular),
                shininess: f64::from(s.material.shininess),
                color: f64::from(pick(s.material.color)),
            })
            .collect();
        let floor = scene.ambient.surface_ambient * scene.ambient.ambient;
        let half = f64::from(cam.width.max(cam.height)) / 2.0;
        let l = v64(scene.light);
        Self {
            width: cam.width,
            height: cam.height,
            hit,
            rot: rotation(f64::from(cam.pan), f64::from(cam.tilt)),
            // spherecast-core holds f at 1e-6 of the half-size (a 179.9999
            // degree view), below f32's resolution of a direction.
            focal: f64::from(cam.focal_length).max(half * 1e-6),
            light: mul(l, 1.0 / len(l)),
            spheres,
            background: match channel {
                Some(x) => scene.background().to_array()[x],
                None => scene.ambient.ambient,
            },
            floor,
            floors: scene
                .spheres()
                .iter()
                .map(|s| pick(s.material.color) * floor)
                .collect(),
            albedo: scene.spheres().iter().map(|s| s.material.albedo).collect(),
            rel: EPS + slack.relative,
            abs: slack.absolute / scale,
        }
    }

    /// Image width.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Image height.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The unit ray direction of pixel `(i, j)`.
    fn ray(&self, i: u32, j: u32) -> V {
        self.ray_at(f64::from(i) + 0.5, f64::from(j) + 0.5)
    }

    /// The unit ray direction through retina point `(x - W/2, y - H/2, f)`.
    fn ray_at(&self, x: f64, y: f64) -> V {
        let q = [
            x - f64::from(self.width) / 2.0,
            y - f64::from(self.height) / 2.0,
            self.focal,
        ];
        let [c0, c1, c2] = self.rot;
        let d = add(add(mul(c0, q[0]), mul(c1, q[1])), mul(c2, q[2]));
        mul(d, 1.0 / len(d))
    }

    /// Uncertainty of a position of magnitude `m` (normalised units).
    fn sigma_pos(&self, m: f64) -> f64 {
        K * (self.rel * m + self.abs)
    }

    fn candidate(&self, k: usize, d: V) -> Option<Candidate> {
        let s = &self.spheres[k];
        let m = len(s.oc) + s.r;
        let sigma_pos = self.sigma_pos(m);
        let b = dot(d, s.oc);
        let c = dot(s.oc, s.oc) - s.r * s.r;
        let disc = b * b - c;
        let sigma_disc = 4.0 * m * sigma_pos;
        if disc < -sigma_disc {
            return None;
        }
        if disc <= sigma_disc {
            // Grazing within rounding: maybe hit, near t = -b.
            let spread = (2.0 * sigma_disc).sqrt() + sigma_pos;
            if -b + spread < 0.0 {
                return None;
            }
            return Some(Candidate {
                k,
                certain: false,
                t: -b,
                lo: -b - spread,
                hi: f64::INFINITY,
                sigma: spread,
                point_ok: false,
            });
        }
        let root = disc.sqrt();
        let sigma = sigma_pos + sigma_disc / (2.0 * root) + K * self.rel * b.abs();
        let (t0, t1) = (-b - root, -b + root);
        let sign = |t: f64| {
            if t > sigma {
                1
            } else if t < -sigma {
                -1
            } else {
                0
            }
        };
        let clear = |t: f64| Candidate {
            k,
            certain: true,
            t,
            lo: t - sigma,
            hi: t + sigma,
            sigma,
            point_ok: true,
        };
        let maybe = |lo: f64| Candidate {
            k,
            certain: false,
            t: lo,
            lo,
            hi: f64::INFINITY,
            sigma,
            point_ok: false,
        };
        match self.hit {
            HitMode::Near => match (sign(t0), sign(t1)) {
                (1, _) => Some(clear(t0)),
                (-1, 1) => Some(clear(t1)),
                (-1, -1) => None,
                // t0 near 0 with t1 in front: surely hit, at t0 or t1.
                (0, 1) => Some(Candidate {
                    lo: t0 - sigma,
                    hi: t1 + sigma,
                    point_ok: false,
                    ..clear(t0)
                }),
                _ => Some(maybe(t0 - sigma)),
            },
            HitMode::Far => match sign(t1) {
                1 => Some(clear(t1)),
                -1 => None,
                _ => Some(maybe(t1 - sigma)),
            },
            mode => unimplemented!("the reference does not know {mode:?}"),
        }
    }

    /// What pixel `(i, j)` may show.
    pub fn expect(&self, i: u32, j: u32) -> Expect {
        self.expect_ray(self.ray(i, j))
    }

    /// What the mean of pixel `(i, j)`'s `n x n` samples may be: an
    /// interval, and whether some sample lies near a discontinuity (then
    /// the interval spans every outcome that sample may show).
    pub fn expect_mean(&self, i: u32, j: u32, n: u32) -> (f64, f64, bool) {
        let (mut lo, mut hi, mut edge) = (0.0, 0.0, false);
        for v in 0..n {
            for u in 0..n {
                let x = f64::from(i) + (f64::from(u) + 0.5) / f64::from(n);
                let y = f64::from(j) + (f64::from(v) + 0.5) / f64::from(n);
                let (l, h) = match self.expect_ray(self.ray_at(x, y)) {
                    Expect::Background => (f64::from(self.background), f64::from(self.background)),
                    Expect::Hit { lo, hi, .. } => (lo, hi),
                    Expect::Edge {
                        background,
                        spheres,
                    } => {
                        edge = true;
                        let bg = f64::from(self.background);
                        let start = if background {
                            (bg, bg)
                        } else {
                            (f64::INFINITY, f64::NEG_INFINITY)
                        };
                        spheres.iter().fold(start, |(l, h), &s| {
                            let floor = f64::from(self.floors[s]);
                            (l.min(floor), h.max(floor + f64::from(self.albedo[s])))
                        })
                    }
                };
                lo += l;
                hi += h;
            }
        }
        let k = f64::from(n * n);
        // The kernels add the n^2 samples' differences from the background
        // in f32 and scale the sum by 1 / n^2: a few roundings of the
        // values and of the background each.
        let rounding = K * EPS * (hi.abs() / k + f64::from(self.background).abs());
        (lo / k - rounding, hi / k + rounding, edge)
    }

    /// Checks a whole frame rendered with `n x n` samples per pixel
    /// against [`Reference::expect_mean`]; returns the number of pixels
    /// with a sample near a discontinuity.
    ///
    /// # Errors
    /// The first pixel outside its interval.
    pub fn check_mean_frame(&self, n: u32, frame: &[f32]) -> Result<usize, String> {
        let mut edges = 0;
        for j in 0..self.height {
            for i in 0..self.width {
                let b = f64::from(frame[(j * self.width + i) as usize]);
                let (lo, hi, edge) = self.expect_mean(i, j, n);
                edges += usize::from(edge);
                if !(lo..=hi).contains(&b) {
                    return Err(format!(
                        "pixel ({i}, {j}) = {b}, expected the mean of its {n}x{n} samples \
                         in {lo}..={hi}"
                    ));
                }
            }
        }
        Ok(edges)
    }

    fn expect_ray(&self, d: V) -> Expect {
        let cands: Vec<Candidate> = (0..self.spheres.len())
            .filter_map(|k| self.candidate(k, d))
            .collect();
        if cands.is_empty() {
            return Expect::Background;
        }
        let index = |c: &Candidate| self.spheres[c.k].index;
        let Some(best) = cands
            .iter()
            .filter(|c| c.certain)
            .min_by(|a, b| a.hi.total_cmp(&b.hi))
            .copied()
        else {
            return Expect::Edge {
                background: true,
                spheres: cands.iter().map(index).collect(),
            };
        };
        let possible: Vec<usize> = cands
            .iter()
            .filter(|c| c.lo <= best.hi)
            .map(index)
            .collect();
        if possible.len() > 1 || !best.point_ok {
            return Expect::Edge {
                background: false,
                spheres: possible,
            };
        }
        self.shade(best, d).unwrap_or(Expect::Edge {
            background: false,
            spheres: possible,
        })
    }

    /// The brightness interval of a clear hit, or `None` when the shading
    /// itself is within rounding of a branch.
    fn shade(&self, hit: Candidate, d: V) -> Option<Expect> {
        let s = &self.spheres[hit.k];
        let sphere = s.index;
        let floor = f64::from(self.floors[sphere]);
        let tint = s.color;
        let unlit = Some(Expect::Hit {
            sphere,
            lo: floor,
            hi: floor,
        });
        let p = mul(d, hit.t);
        let sigma_p = hit.sigma + K * self.rel * hit.t;
        let m = mul(add(p, s.oc), 1.0 / s.r);
        let sigma_m = (sigma_p + self.sigma_pos(len(s.oc) + s.r)) / s.r + K * self.rel;
        let v = mul(d, -1.0);
        let (ml, mv, vl) = (dot(m, self.light), dot(m, v), dot(v, self.light));
        let near_zero = |x: f64| x.abs() <= sigma_m;
        if self.hit == HitMode::Near {
            if near_zero(mv) {
                return None;
            }
            if mv < 0.0 {
                return unlit;
            }
        }
        if near_zero(ml) {
            return None;
        }
        if ml < 0.0 {
            return unlit;
        }
        let mut doubtful = false;
        for o in self.spheres.iter().filter(|o| o.index != s.index) {
            let w = add(p, o.oc);
            let (b, c) = (dot(self.light, w), dot(w, w) - o.r * o.r);
            let disc = b * b - c;
            let mw = len(w) + o.r;
            let sigma_w = sigma_p + self.sigma_pos(len(o.oc) + o.r);
            let sigma_d = 4.0 * mw * sigma_w + K * self.rel * mw * mw;
            if disc < -sigma_d {
                continue;
            }
            if disc <= sigma_d {
                doubtful |= -b + (2.0 * sigma_d).sqrt() + sigma_w >= 0.0;
                continue;
            }
            let far = -b + disc.sqrt();
            let sigma_f = sigma_w + sigma_d / (2.0 * disc.sqrt()) + K * self.rel * b.abs();
            if far > sigma_f {
                return unlit;
            }
            doubtful |= far >= -sigma_f;
        }
        if doubtful {
            return None;
        }
        let cgl = 2.0 * ml * mv - vl;
        let sigma_cgl = 2.0 * (ml.abs() + mv.abs()) * sigma_m + 4.0 * K * self.rel;
        let spec = |x: f64| {
            if x > 0.0 {
                x.min(1.0).powf(s.shininess)
            } else {
                0.0
            }
        };
        let (sp, a) = (s.specular, s.albedo);
        let spec_lo = (spec(cgl - sigma_cgl) - POW_ERROR).max(0.0);
        let spec_hi = spec(cgl + sigma_cgl) + POW_ERROR;
        let refl_lo = (sp * spec_lo + tint * (1.0 - sp) * (ml - sigma_m)).min(1.0);
        let refl_hi = (sp * spec_hi + tint * (1.0 - sp) * (ml + sigma_m)).min(1.0);
        let rounding = K * EPS * (floor + a);
        Some(Expect::Hit {
            sphere,
            lo: floor + a * refl_lo - rounding,
            hi: floor + a * refl_hi + rounding,
        })
    }

    /// Whether `b` lies in `[k*A, k*A + a]` of sphere `sphere` (in `f32`,
    /// as the kernels add).
    pub fn in_sphere_range(&self, sphere: usize, b: f32) -> bool {
        b >= self.floors[sphere] && b <= self.floors[sphere] + self.albedo[sphere]
    }

    /// Checks a kernel's brightness `b` of pixel `(i, j)`.
    ///
    /// # Errors
    /// What was expected and what was found.
    pub fn check(&self, i: u32, j: u32, b: f32) -> Result<Expect, String> {
        let e = self.expect(i, j);
        let ok = b.is_finite()
            && match &e {
                Expect::Background => b == self.background,
                Expect::Hit { sphere, lo, hi } => {
                    self.in_sphere_range(*sphere, b) && (*lo..=*hi).contains(&f64::from(b))
                }
                Expect::Edge {
                    background,
                    spheres,
                } => {
                    (*background && b == self.background)
                        || spheres.iter().any(|&s| self.in_sphere_range(s, b))
                }
            };
        if ok {
            Ok(e)
        } else {
            Err(format!(
                "pixel ({i}, {j}) = {b:?}, expected {e:?} (A = {:?}, k*A = {:?})",
                self.background, self.floor
            ))
        }
    }

    /// The 8-bit level of brightness `b` under the `bound` tone of white
    /// `white`, before rounding: `255 * clamp(b / white, 0, 1)`.
    pub fn level(b: f64, white: f32) -> f64 {
        255.0 * (b / f64::from(white)).clamp(0.0, 1.0)
    }

    /// Checks an 8-bit image of the `bound` tone with white `white` (row
    /// major, such as a golden PNG) against the reference:
    ///
    /// - a background pixel must be exactly the level of `A`;
    /// - a decided hit must lie within `tolerance` levels of the
    ///   reference's brightness interval (as levels before rounding);
    /// - an edge pixel must be the background's level or within
    ///   `tolerance` of the levels `[k*A, k*A + a]` of a sphere it may show.
    ///
    /// # Errors
    /// The first pixel that breaks a rule: its level, the expected levels,
    /// by how much it missed and the tolerance.
    pub fn check_levels(
        &self,
        white: f32,
        levels: &[u8],
        tolerance: f64,
    ) -> Result<LevelReport, String> {
        let n = self.width as usize * self.height as usize;
        if levels.len() != n {
            return Err(format!("{} levels for {n} pixels", levels.len()));
        }
        let background = ToneMap::bound(white).to_u8(self.background);
        let range = |s: usize| {
            let floor = f64::from(self.floors[s]);
            let top = floor + f64::from(self.albedo[s]);
            (
                Self::level(floor, white) - tolerance,
                Self::level(top, white) + tolerance,
            )
        };
        let mut report = LevelReport {
            pixels: n,
            ..LevelReport::default()
        };
        for j in 0..self.height {
            for i in 0..self.width {
                let g = levels[(j * self.width + i) as usize];
                let x = f64::from(g);
                let e = self.expect(i, j);
                let ok = match &e {
                    Expect::Background => g == background,
                    Expect::Hit { sphere, lo, hi } => {
                        let (lo, hi) = (Self::level(*lo, white), Self::level(*hi, white));
                        report.widest = report.widest.max(hi - lo);
                        report.loose += usize::from(hi - lo > LOOSE_LEVELS);
                        let outside = (lo - x).max(x - hi).max(0.0);
                        report.worst = report.worst.max(outside);
                        let (min, max) = range(*sphere);
                        outside <= tolerance && (min..=max).contains(&x)
                    }
                    Expect::Edge {
                        background: miss,
                        spheres,
                    } => {
                        report.edges += 1;
                        (*miss && g == background)
                            || spheres.iter().any(|&s| {
                                let (min, max) = range(s);
                                (min..=max).contains(&x)
                            })
                    }
                };
                if !ok {
                    let want = match &e {
                        Expect::Hit { lo, hi, .. } => {
                            let (lo, hi) = (Self::level(*lo, white), Self::level(*hi, white));
                            let off = (lo - x).max(x - hi);
                            format!("levels {lo:.3}..={hi:.3} (off by {off:.3})")
                        }
                        Expect::Background => format!("the background's level {background}"),
                        Expect::Edge { .. } => format!("{e:?}"),
                    };
                    return Err(format!(
                        "pixel ({i}, {j}) = level {g}, expected {want} \
                         within a tolerance of {tolerance} (white {white:?})"
                    ));
                }
            }
        }
        Ok(report)
    }

    /// Checks a whole frame (row-major brightness); returns the number of
    /// edge pixels.
    ///
    /// # Errors
    /// The first pixel that fails [`Reference::check`].
    pub fn check_frame(&self, frame: &[f32]) -> Result<usize, String> {
        let mut edges = 0;
        for j in 0..self.height {
            for i in 0..self.width {
                let b = frame[(j * self.width + i) as usize];
                if let Expect::Edge { .. } = self.check(i, j, b)? {
                    edges += 1;
                }
            }
        }
        Ok(edges)
    }
}
