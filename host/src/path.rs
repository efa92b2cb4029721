//! Camera paths: how a scene's camera moves over time, for `spherecast
//! animate` and `spherecast view`.
//!
//! A scene file may carry one `[camera_path]` table in one of three forms
//! (the README's "Camera paths" section has the reference):
//!
//! - keyframes, `[[camera_path.key]]`: a `time` in seconds and any of
//!   `eye`, `pan`, `tilt`, `focal_length`. Each value is interpolated
//!   linearly between the keys that set it (angles in degrees, no
//!   wrapping: 0 to 360 is a full turn) and holds before the first and
//!   after the last of them; a value no key sets stays the `[camera]`'s.
//! - an orbit, `[camera_path.orbit]`: the eye circles a point at a
//!   horizontal `radius` and a `height`, `turns` times in `seconds`,
//!   always looking at the point ([`look_at`]).
//! - moves, `[[camera_path.move]]`: the model's track / pan / tilt steps,
//!   each taking `seconds`, accumulating from the `[camera]` as MODEL.md's
//!   moves do (`hold = true` is a pause).
//!
//! Parsing ([`PathTable`], read by [`scene_file`](crate::scene_file))
//! keeps the file's shape; [`PathTable::compile`] checks it and gives a
//! [`CameraPath`], whose [`CameraPath::camera_at`] is the camera at a time.

use serde::Deserialize;

use crate::scene_file::three;
use spherecast_core::{Camera, Vec3};

/// The `[camera_path]` table as written. Exactly one of its three forms
/// must be given.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathTable {
    /// Keyframes, `[[camera_path.key]]`.
    #[serde(default)]
    key: Option<Vec<KeyTable>>,
    /// An orbit, `[camera_path.orbit]`.
    #[serde(default)]
    orbit: Option<OrbitTable>,
    /// Moves, `[[camera_path.move]]`.
    #[serde(default, rename = "move")]
    moves: Option<Vec<MoveTable>>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct KeyTable {
    time: f64,
    #[serde(default, with = "three::option")]
    eye: Option<[f64; 3]>,
    pan: Option<f64>,
    tilt: Option<f64>,
    focal_length: Option<f64>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct OrbitTable {
    #[serde(with = "three")]
    center: [f64; 3],
    radius: f64,
    #[serde(default)]
    height: f64,
    #[serde(default = "one")]
    turns: f64,
    seconds: f64,
    #[serde(default)]
    start: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MoveTable {
    seconds: f64,
    #[serde(default, with = "three::option")]
    track: Option<[f64; 3]>,
    pan: Option<f64>,
    tilt: Option<f64>,
    #[serde(default)]
    hold: bool,
}

/// A checked camera path: the camera as a function of time.
#[derive(Clone, Debug, PartialEq)]
pub enum CameraPath {
    /// Values interpolated between keys (keyframes and moves).
    Keys(Keys),
    /// An orbit around a point.
    Orbit(Orbit),
}

/// Each camera value's own keys, `(time, value)` with times increasing.
/// An empty list leaves that value to the scene's camera.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Keys {
    /// Eye positions.
    pub eye: Vec<(f64, [f64; 3])>,
    /// Pan angles, degrees.
    pub pan: Vec<(f64, f64)>,
    /// Tilt angles, degrees.
    pub tilt: Vec<(f64, f64)>,
    /// Focal lengths, pixels.
    pub focal_length: Vec<(f64, f64)>,
}

/// The eye circling `center` in the horizontal (x-z) plane, looking at it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    /// The point kept in view.
    pub center: [f64; 3],
    /// Horizontal distance from the eye to the point (`> 0`).
    pub radius: f64,
    /// The eye's y minus the point's y (negative: above, as y is down).
    pub height: f64,
    /// Full turns over the orbit (negative: the other way).
    pub turns: f64,
    /// The orbit's length in seconds (`> 0`).
    pub seconds: f64,
    /// The eye's starting angle in degrees: 0 puts it on the -z side of
    /// the point (looking along +z); the angle grows as the pan does.
    pub start: f64,
}

impl Orbit {
    /// The eye's angle around the point at time `t` (degrees), holding
    /// before 0 and after the end.
    fn angle(&self, t: f64) -> f64 {
        let s = (t / self.seconds).clamp(0.0, 1.0);
        self.start + 360.0 * self.turns * s
    }
}

/// The pan and tilt (degrees) that turn a camera at `eye` to look at
/// `target`, in MODEL.md's conventions (`R = Ry(pan) Rx(tilt)`, whose
/// forward axis is `(sin p cos t, -sin t, cos p cos t)`): pan in
/// `(-180, 180]`, tilt in `[-90, 90]`. A target straight above or below
/// gets pan 0.
pub fn look_at(eye: [f64; 3], target: [f64; 3]) -> (f64, f64) {
    let d = [target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]];
    let horizontal = d[0].hypot(d[2]);
    let pan = if horizontal == 0.0 {
        0.0
    } else {
        d[0].atan2(d[2]).to_degrees()
    };
    let tilt = (-d[1]).atan2(horizontal).to_degrees();
    (pan, tilt)
}

/// `a` at `s = 0`, `b` at `s = 1`, exactly at both ends (and `a` all
/// along when the two are equal).
fn lerp(a: f64, b: f64, s: f64) -> f64 {
    if a == b { a } else { a * (1.0 - s) + b * s }
}

/// The value of one channel's keys at time `t`.
fn sample<T: Copy>(keys: &[(f64, T)], t: f64, mix: impl Fn(T, T, f64) -> T) -> Option<T> {
    let (first, last) = (keys.first()?, keys.last()?);
    if t.is_nan() || t <= first.0 {
        return Some(first.1);
    }
    if t >= last.0 {
        return Some(last.1);
    }
    // The first key after t; t lies between it and the one before.
    let next = keys.partition_point(|&(time, _)| time <= t);
    let (t0, a) = keys[next - 1];
    let (t1, b) = keys[next];
    Some(mix(a, b, (t - t0) / (t1 - t0)))
}

impl CameraPath {
    /// The time of its last key (or the orbit's length), in seconds.
    pub fn duration(&self) -> f64 {
        match self {
            CameraPath::Keys(keys) => [
                keys.eye.last().map(|k| k.0),
                keys.pan.last().map(|k| k.0),
                keys.tilt.last().map(|k| k.0),
                keys.focal_length.last().map(|k| k.0),
            ]
            .into_iter()
            .flatten()
            .fold(0.0, f64::max),
            CameraPath::Orbit(orbit) => orbit.seconds,
        }
    }

    /// `base` (the scene's camera) moved to where the path has it at time
    /// `t` seconds: what a frame at `t` renders. Image size and whatever
    /// the path does not set come from `base`.
    pub fn camera_at(&self, base: &Camera, t: f64) -> Camera {
        let mut camera = *base;
        match self {
            CameraPath::Keys(keys) => {
                let scalar = |a: f64, b: f64, s: f64| lerp(a, b, s);
                if let Some(eye) = sample(&keys.eye, t, |a: [f64; 3], b: [f64; 3], s| {
                    [
                        lerp(a[0], b[0], s),
                        lerp(a[1], b[1], s),
                        lerp(a[2], b[2], s),
                    ]
                }) {
                    camera.eye = vec3(eye);
                }
                if let Some(pan) = sample(&keys.pan, t, scalar) {
                    camera.pan = pan as f32;
                }
                if let Some(tilt) = sample(&keys.tilt, t, scalar) {
                    camera.tilt = tilt as f32;
                }
                if let Some(f) = sample(&keys.focal_length, t, scalar) {
                    camera.focal_length = f as f32;
                }
            }
            CameraPath::Orbit(orbit) => {
                let angle = orbit.angle(t);
                let (sin, cos) = angle.to_radians().sin_cos();
                let c = orbit.center;
                let eye = [
                    c[0] - orbit.radius * sin,
                    c[1] + orbit.height,
                    c[2] - orbit.radius * cos,
                ];
                camera.eye = vec3(eye);
                // Looking at the centre: the pan is the angle itself
                // (unwrapped, so it turns smoothly past 180), the tilt
                // that of look_at.
                camera.pan = angle as f32;
                camera.tilt = look_at(eye, c).1 as f32;
            }
        }
        camera
    }
}

fn vec3(v: [f64; 3]) -> Vec3 {
    Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

/// The largest time or number a path may hold: within `f32`'s range, so
/// that a camera made from it is finite.
const LIMIT: f64 = f32::MAX as f64;

/// Checks a number: finite, within `f32`'s range.
fn finite(name: &str, x: f64) -> Result<f64, String> {
    if x.is_finite() && x.abs() <= LIMIT {
        Ok(x)
    } else {
        Err(format!("{name}: must be a finite number"))
    }
}

fn finite3(name: &str, v: [f64; 3]) -> Result<[f64; 3], String> {
    for x in v {
        finite(name, x)?;
    }
    Ok(v)
}

fn positive(name: &str, x: f64) -> Result<f64, String> {
    let x = finite(name, x)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(format!("{name} = {}: must be > 0", shortest(x)))
    }
}

/// A number as a person writes it (`1.5`, `-2`).
fn shortest(x: f64) -> String {
    let text = format!("{x:?}");
    match text.strip_suffix(".0") {
        Some(whole) => whole.to_owned(),
        None => text,
    }
}

impl PathTable {
    /// Checks the table and builds its path, starting from `camera` (the
    /// scene's, which moves accumulate on).
    ///
    /// # Errors
    /// One line naming the field (`camera_path.key[2].time = 1: ...`): no
    /// form or more than one, a number that is not finite, a time that
    /// does not increase, a key or move that sets nothing, a focal length,
    /// radius or length that is not positive.
    pub fn compile(&self, camera: &Camera) -> Result<CameraPath, String> {
        match (&self.key, &self.orbit, &self.moves) {
            (Some(keys), None, None) => keyframes(keys).map(CameraPath::Keys),
            (None, Some(orbit), None) => orbit_path(orbit).map(CameraPath::Orbit),
            (None, None, Some(moves)) => move_path(moves, camera).map(CameraPath::Keys),
            (None, None, None) => Err("camera_path: give one of [[camera_path.key]], \
                 [camera_path.orbit] or [[camera_path.move]]"
                .to_owned()),
            _ => Err("camera_path: give only one of [[camera_path.key]], \
                 [camera_path.orbit] and [[camera_path.move]]"
                .to_owned()),
        }
    }
}

fn keyframes(tables: &[KeyTable]) -> Result<Keys, String> {
    if tables.is_empty() {
        return Err("camera_path.key: needs at least one key".to_owned());
    }
    let mut keys = Keys::default();
    let mut previous: Option<f64> = None;
    for (i, key) in tables.iter().enumerate() {
        let at = |field: &str| format!("camera_path.key[{i}].{field}");
        let time = finite(&at("time"), key.time)?;
        if time < 0.0 {
            return Err(format!("{} = {}: must be >= 0", at("time"), shortest(time)));
        }
        if let Some(before) = previous
            && time <= before
        {
            return Err(format!(
                "{} = {}: must be greater than the previous key's time ({})",
                at("time"),
                shortest(time),
                shortest(before)
            ));
        }
        previous = Some(time);
        if key.eye.is_none()
            && key.pan.is_none()
            && key.tilt.is_none()
            && key.focal_length.is_none()
        {
            return Err(format!(
                "camera_path.key[{i}]: sets none of eye, pan, tilt, focal_length"
            ));
        }
        if let Some(eye) = key.eye {
            keys.eye.push((time, finite3(&at("eye"), eye)?));
        }
        if let Some(pan) = key.pan {
            keys.pan.push((time, finite(&at("pan"), pan)?));
        }
        if let Some(tilt) = key.tilt {
            keys.tilt.push((time, finite(&at("tilt"), tilt)?));
        }
        if let Some(f) = key.focal_length {
            let f = positive(&at("focal_length"), f)?;
            // The camera holds it in f32: a focal length that rounds to 0
            // there is no lens.
            if f as f32 == 0.0 {
                return Err(format!(
                    "{} = {}: rounds to 0 in a 32-bit float (the smallest is {:e})",
                    at("focal_length"),
                    shortest(f),
                    f32::from_bits(1)
                ));
            }
            keys.focal_length.push((time, f));
        }
    }
    Ok(keys)
}

fn orbit_path(o: &OrbitTable) -> Result<Orbit, String> {
    let at = |field: &str| format!("camera_path.orbit.{field}");
    let orbit = Orbit {
        center: finite3(&at("center"), o.center)?,
        radius: positive(&at("radius"), o.radius)?,
        height: finite(&at("height"), o.height)?,
        turns: finite(&at("turns"), o.turns)?,
        seconds: positive(&at("seconds"), o.seconds)?,
        start: finite(&at("start"), o.start)?,
    };
    // Every camera of the orbit must be finite in f32: the eye's farthest
    // reach on each axis, and the last pan (the first is `start`).
    let c = orbit.center;
    let reach = [
        c[0].abs() + orbit.radius,
        (c[1] + orbit.height).abs(),
        c[2].abs() + orbit.radius,
    ];
    if reach.iter().any(|&x| x > LIMIT) {
        return Err(format!(
            "{}: center, radius and height take the eye beyond f32's range (3.4e38)",
            at("radius")
        ));
    }
    if orbit.angle(orbit.seconds).abs() > LIMIT {
        return Err(format!(
            "{} = {}: start + 360 * turns is beyond f32's range (3.4e38)",
            at("turns"),
            shortest(orbit.turns)
        ));
    }
    Ok(orbit)
}

/// Moves as keys: one key with every value at time 0 (the scene's
/// camera), then one at the end of each move with the moved camera.
fn move_path(moves: &[MoveTable], camera: &Camera) -> Result<Keys, String> {
    if moves.is_empty() {
        return Err("camera_path.move: needs at least one move".to_owned());
    }
    let mut eye = camera.eye.to_array().map(f64::from);
    let mut pan = f64::from(camera.pan);
    let mut tilt = f64::from(camera.tilt);
    let mut time = 0.0;
    let mut keys = Keys::default();
    let push = |keys: &mut Keys, time, eye, pan, tilt| {
        keys.eye.push((time, eye));
        keys.pan.push((time, pan));
        keys.tilt.push((time, tilt));
    };
    push(&mut keys, time, eye, pan, tilt);
    for (i, m) in moves.iter().enumerate() {
        let at = |field: &str| format!("camera_path.move[{i}].{field}");
        let seconds = positive(&at("seconds"), m.seconds)?;
        let moves_something = m.track.is_some() || m.pan.is_some() || m.tilt.is_some();
        match (moves_something, m.hold) {
            (false, false) => {
                return Err(format!(
                    "camera_path.move[{i}]: sets none of track, pan, tilt (hold = true pauses)"
                ));
            }
            (true, true) => {
                return Err(format!(
                    "camera_path.move[{i}]: hold = true pauses, so it takes no track, pan or tilt"
                ));
            }
            _ => {}
        }
        if let Some(v) = m.track {
            let v = finite3(&at("track"), v)?;
            // In f32, as Camera::track adds: the keys then hold exactly the
            // cameras that the model's moves give.
            let moved = Vec3::from_array(eye.map(|x| x as f32))
                + Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32);
            if !moved.is_finite() {
                return Err(format!(
                    "{}: moves the eye beyond f32's range (3.4e38)",
                    at("track")
                ));
            }
            eye = moved.to_array().map(f64::from);
        }
        // The angles as the moves add them, in f32.
        let turn = |field: &str, angle: f64, d: Option<f64>| -> Result<f64, String> {
            let Some(d) = d else { return Ok(angle) };
            let turned = angle as f32 + finite(&at(field), d)? as f32;
            if turned.is_finite() {
                Ok(f64::from(turned))
            } else {
                Err(format!(
                    "{}: turns the {field} beyond f32's range (3.4e38)",
                    at(field)
                ))
            }
        };
        pan = turn("pan", pan, m.pan)?;
        tilt = turn("tilt", tilt, m.tilt)?;
        time += seconds;
        finite(&at("seconds"), time)?;
        push(&mut keys, time, eye, pan, tilt);
    }
    Ok(keys)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Any keys either fail with one line or give a finite camera with
        /// a positive focal length at every time, holding at the ends.
        #[test]
        fn any_keys_give_a_finite_camera_or_one_line(
            keys in proptest::collection::vec(
                (-1.0f64..10.0, proptest::option::of(-1e3f64..1e3), proptest::option::of(-1.0f64..1e3)),
                0..6,
            ),
            t in -2.0f64..12.0,
        ) {
            let mut text = String::new();
            for (time, pan, f) in &keys {
                text += &format!("[[key]]\ntime = {time:?}\n");
                if let Some(pan) = pan {
                    text += &format!("pan = {pan:?}\n");
                }
                if let Some(f) = f {
                    text += &format!("focal_length = {f:?}\n");
                }
            }
            match table(&text).unwrap().compile(&base()) {
                Err(message) => prop_assert!(!message.contains('\n')),
                Ok(path) => {
                    let cam = path.camera_at(&base(), t);
                    prop_assert!(cam.pan.is_finite() && cam.focal_length > 0.0);
                    let end = path.camera_at(&base(), path.duration());
                    prop_assert_eq!(path.camera_at(&base(), path.duration() + 1.0), end);
                    let _ = path.camera_at(&base(), f64::NAN);
                }
            }
        }
    }

    fn table(text: &str) -> Result<PathTable, toml::de::Error> {
        toml::from_str(text)
    }

    fn base() -> Camera {
        Camera::new(Vec3::new(1.0, 2.0, 3.0), 50.0, 64, 48)
    }

    #[test]
    fn keys_interpolate_each_value_between_the_keys_that_set_it_and_hold_outside() {
        let path = table(
            "[[key]]\ntime = 1\npan = 0\neye = [0, 0, 0]\n\
             [[key]]\ntime = 2\ntilt = 10\n\
             [[key]]\ntime = 3\npan = 360\neye = [10, -20, 40]\n",
        )
        .unwrap()
        .compile(&base())
        .unwrap();
        assert_eq!(path.duration(), 3.0);
        let at = |t| path.camera_at(&base(), t);
        // Before the first key: held; the focal length no key sets is the
        // scene's.
        assert_eq!(at(0.0).pan, 0.0);
        assert_eq!(at(0.0).eye, Vec3::ZERO);
        assert_eq!(at(0.0).focal_length, 50.0);
        // No wrapping: halfway from 0 to 360 is 180.
        assert_eq!(at(2.0).pan, 180.0);
        assert_eq!(at(2.5).eye, Vec3::new(7.5, -15.0, 30.0));
        // One tilt key: held everywhere.
        assert_eq!(at(0.5).tilt, 10.0);
        assert_eq!(at(9.0).tilt, 10.0);
        assert_eq!(at(9.0).pan, 360.0);
        // Exactly the key's value at its time.
        assert_eq!(at(3.0).eye, Vec3::new(10.0, -20.0, 40.0));
    }

    #[test]
    fn look_at_follows_model_md_conventions() {
        // Straight ahead, right, up (toward -y), down and behind.
        assert_eq!(look_at([0.0; 3], [0.0, 0.0, 5.0]), (0.0, 0.0));
        assert_eq!(look_at([0.0; 3], [5.0, 0.0, 0.0]), (90.0, 0.0));
        assert_eq!(look_at([0.0; 3], [0.0, -5.0, 5.0]).1, 45.0);
        assert_eq!(look_at([0.0; 3], [0.0, 5.0, 5.0]).1, -45.0);
        assert_eq!(look_at([0.0; 3], [0.0, 0.0, -5.0]).0, 180.0);
        // The camera's forward axis R (0, 0, 1) points at the target.
        for target in [[3.0, -4.0, 12.0], [-7.0, 2.0, -1.0], [0.5, 9.0, 0.25]] {
            let (pan, tilt) = look_at([1.0, 1.0, 1.0], target);
            let mut camera = Camera::new(Vec3::ONE, 1.0, 1, 1);
            camera.pan = pan as f32;
            camera.tilt = tilt as f32;
            let forward = camera.rotation() * Vec3::Z;
            let to = (Vec3::from_array(target.map(|x| x as f32)) - Vec3::ONE).normalize();
            assert!(
                (forward - to).length() < 1e-5,
                "{target:?}: {forward} vs {to}"
            );
        }
    }

    #[test]
    fn an_orbit_keeps_its_point_in_the_middle_of_the_view() {
        let path = table(
            "[orbit]\ncenter = [10, -5, 100]\nradius = 50\nheight = -30\nturns = 1.5\nseconds = 3\n",
        )
        .unwrap()
        .compile(&base())
        .unwrap();
        for t in [0.0, 0.4, 1.0, 2.2, 3.0] {
            let cam = path.camera_at(&base(), t);
            let to_center = (Vec3::new(10.0, -5.0, 100.0) - cam.eye).normalize();
            let forward = cam.rotation() * Vec3::Z;
            assert!((forward - to_center).length() < 1e-5, "t = {t}");
            let horizontal = Vec3::new(cam.eye.x - 10.0, 0.0, cam.eye.z - 100.0).length();
            assert!((horizontal - 50.0).abs() < 1e-3);
            assert_eq!(cam.eye.y, -35.0);
        }
        // The pan turns on past 180 without wrapping: 1.5 turns.
        assert_eq!(path.camera_at(&base(), 3.0).pan, 540.0);
        assert_eq!(
            path.camera_at(&base(), 0.0).eye,
            Vec3::new(10.0, -35.0, 50.0)
        );
    }

    #[test]
    fn moves_accumulate_from_the_scenes_camera() {
        let path = table(
            "[[move]]\nseconds = 1\ntrack = [0, 0, 100]\n\
             [[move]]\nseconds = 0.5\nhold = true\n\
             [[move]]\nseconds = 2\npan = 15\ntilt = -15\n\
             [[move]]\nseconds = 1\ntilt = -50\n",
        )
        .unwrap()
        .compile(&base())
        .unwrap();
        assert_eq!(path.duration(), 4.5);
        let at = |t| path.camera_at(&base(), t);
        assert_eq!(at(0.0), base());
        assert_eq!(at(1.0).eye, Vec3::new(1.0, 2.0, 103.0));
        assert_eq!(at(1.25), at(1.0));
        assert_eq!((at(2.5).pan, at(2.5).tilt), (7.5, -7.5));
        assert_eq!((at(3.5).pan, at(3.5).tilt), (15.0, -15.0));
        assert_eq!((at(4.5).pan, at(4.5).tilt), (15.0, -65.0));
        assert_eq!(at(4.5).eye, Vec3::new(1.0, 2.0, 103.0));
    }

    #[test]
    fn bad_paths_are_one_line_naming_the_field() {
        let cases = [
            ("", "give one of"),
            ("key = []", "camera_path.key: needs at least one key"),
            (
                "[orbit]\ncenter = [0,0,0]\nradius = 1\nseconds = 1\n[[key]]\ntime = 0\npan = 1\n",
                "give only one of",
            ),
            (
                "[[key]]\ntime = 0\npan = 1\n[[key]]\ntime = 2\npan = 2\n[[key]]\ntime = 2\npan = 3\n",
                "camera_path.key[2].time = 2: must be greater than the previous key's time (2)",
            ),
            (
                "[[key]]\ntime = 1\npan = 1\n[[key]]\ntime = 0.5\npan = 2\n",
                "camera_path.key[1].time = 0.5: must be greater",
            ),
            (
                "[[key]]\ntime = 0\npan = 1\n[[key]]\ntime = 1\n",
                "camera_path.key[1]: sets none of eye, pan, tilt, focal_length",
            ),
            (
                "[[key]]\ntime = -1\npan = 1\n",
                "camera_path.key[0].time = -1: must be >= 0",
            ),
            (
                "[[key]]\ntime = nan\npan = 1\n",
                "camera_path.key[0].time: must be a finite number",
            ),
            (
                "[[key]]\ntime = 0\neye = [0, inf, 0]\n",
                "camera_path.key[0].eye: must be a finite number",
            ),
            (
                "[[key]]\ntime = 0\npan = 1e300\n",
                "camera_path.key[0].pan: must be a finite number",
            ),
            (
                "[[key]]\ntime = 0\nfocal_length = 0\n",
                "camera_path.key[0].focal_length = 0: must be > 0",
            ),
            (
                "[orbit]\ncenter = [0,0,0]\nradius = -2\nseconds = 1\n",
                "camera_path.orbit.radius = -2: must be > 0",
            ),
            (
                "[orbit]\ncenter = [0,0,0]\nradius = 2\nseconds = 0\n",
                "camera_path.orbit.seconds = 0: must be > 0",
            ),
            (
                "[[move]]\nseconds = 1\n",
                "camera_path.move[0]: sets none of track, pan, tilt",
            ),
            (
                "[[move]]\nseconds = 1\npan = 1\n[[move]]\nseconds = 1\nhold = true\ntilt = 2\n",
                "camera_path.move[1]: hold = true pauses",
            ),
            (
                "[[move]]\nseconds = -1\npan = 1\n",
                "camera_path.move[0].seconds = -1: must be > 0",
            ),
        ];
        for (text, expected) in cases {
            let message = table(text).unwrap().compile(&base()).unwrap_err();
            assert!(message.contains(expected), "{text:?}: {message}");
            assert!(!message.contains('\n'), "{message}");
        }
    }
}
