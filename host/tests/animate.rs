//! `spherecast animate`, run for real: every frame of an animation is the
//! image `spherecast render` makes of the scene with the camera at that
//! frame's time (both kernels, grey and colour, with the rendering
//! options), in an APNG or a folder of frames; the report preset passes
//! through the report's figures; bad input is one line, status 2, and
//! leaves no file and no folder.

mod common;

use std::fs;
use std::path::Path;

use common::{fails, succeeds};

/// An APNG's frame count, plays (0: for ever) and first frame delay.
fn animation_control(path: &Path) -> (u32, u32, (u16, u16)) {
    let decoder = png::Decoder::new(std::io::BufReader::new(fs::File::open(path).unwrap()));
    let reader = decoder.read_info().unwrap();
    let info = reader.info();
    let actl = info.animation_control().expect("an animated PNG");
    let fctl = info.frame_control().expect("a frame control");
    (
        actl.num_frames,
        actl.num_plays,
        (fctl.delay_num, fctl.delay_den),
    )
}

/// The frames of an (A)PNG file: `(width, height, channels, samples)`
/// each.
fn decode_frames(path: &Path) -> Vec<(u32, u32, usize, Vec<u8>)> {
    let decoder = png::Decoder::new(std::io::BufReader::new(fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let count = reader
        .info()
        .animation_control()
        .map_or(1, |a| a.num_frames);
    let mut frames = Vec::new();
    for _ in 0..count {
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(info.bit_depth, png::BitDepth::Eight);
        let channels = match info.color_type {
            png::ColorType::Grayscale => 1,
            png::ColorType::Rgb => 3,
            other => panic!("{other:?}"),
        };
        buf.truncate(info.buffer_size());
        frames.push((info.width, info.height, channels, buf));
    }
    frames
}

const HEAD: &str = "[image]\nwidth = 48\nheight = 36\nambient = 0.4\n";
const LIGHT: &str = "[light]\ndirection = [-1.0, -3.0, -1.0]\n";
const GREY_SPHERES: &str = "\
[[sphere]]\ncenter = [0.0, 0.0, 40.0]\nradius = 10.0\nalbedo = 1.0\nspecular = 0.5\nshininess = 8.0\n\
[[sphere]]\ncenter = [14.0, 6.0, 55.0]\nradius = 8.0\nalbedo = 0.8\n";
const COLOUR_SPHERES: &str = "\
[[sphere]]\ncenter = [0.0, 0.0, 40.0]\nradius = 10.0\nalbedo = 1.0\nspecular = 0.5\nshininess = 8.0\ncolor = [1.0, 0.3, 0.1]\n\
[[sphere]]\ncenter = [14.0, 6.0, 55.0]\nradius = 8.0\nalbedo = 0.8\ncolor = [0.2, 0.5, 1.0]\n";

/// A camera table.
fn camera(eye: [f32; 3], f: f32, pan: f32, tilt: f32) -> String {
    format!(
        "[camera]\neye = [{}, {}, {}]\nfocal_length = {f:?}\npan = {pan:?}\ntilt = {tilt:?}\n",
        eye[0], eye[1], eye[2]
    )
}

/// Two keys a second apart whose values at quarter seconds are exact in
/// binary: the camera at `t` is `camera_at(t)`.
const KEYS: &str = "\
[[camera_path.key]]\ntime = 0.0\neye = [0.0, 0.0, -20.0]\npan = 0.0\ntilt = 0.0\nfocal_length = 30.0\n\
[[camera_path.key]]\ntime = 1.0\neye = [10.0, -4.0, -10.0]\npan = 10.0\ntilt = -6.0\nfocal_length = 40.0\n";

fn camera_at(t: f32) -> String {
    let mix = |a: f32, b: f32| a * (1.0 - t) + b * t;
    camera(
        [mix(0.0, 10.0), mix(0.0, -4.0), mix(-20.0, -10.0)],
        mix(30.0, 40.0),
        mix(0.0, 10.0),
        mix(0.0, -6.0),
    )
}

#[test]
fn every_frame_is_the_render_of_the_scene_at_its_time() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // More spheres than an inline frame holds: the path's frames are
    // large ones, each prepared again in the storage of the one before.
    let many: String = (0..300)
        .map(|i| {
            let (x, y) = ((i % 20) as f32 * 1.6 - 15.0, (i / 20) as f32 * 1.6 - 12.0);
            format!("[[sphere]]\ncenter = [{x:?}, {y:?}, 60.0]\nradius = 0.6\nalbedo = 1.0\n")
        })
        .collect();
    for (spheres, channels) in [(GREY_SPHERES, 1), (COLOUR_SPHERES, 3), (many.as_str(), 1)] {
        // The file's [camera] is not where the path starts: the path wins.
        let scene = format!(
            "{HEAD}{}{LIGHT}{spheres}{KEYS}",
            camera([5.0; 3], 9.0, 1.0, 2.0)
        );
        fs::write(d.join("path.toml"), scene).unwrap();
        for kernel in ["simd", "scalar"] {
            for extra in [&[][..], &["--samples", "2", "--encoding", "srgb"]] {
                let mut args = vec![
                    "animate",
                    "path.toml",
                    "-o",
                    "anim.png",
                    "--fps",
                    "4",
                    "--frames",
                    "5",
                    "--kernel",
                    kernel,
                    "--threads",
                    "2",
                ];
                args.extend(extra);
                let run = succeeds(d, &args);
                assert!(
                    run.stdout.contains("5 frames of 48x36 at 4 fps"),
                    "{}",
                    run.stdout
                );
                let frames = decode_frames(&d.join("anim.png"));
                assert_eq!(frames.len(), 5);
                assert_eq!(animation_control(&d.join("anim.png")), (5, 0, (1, 4)));
                for (k, frame) in frames.iter().enumerate() {
                    let t = k as f32 / 4.0;
                    let still = format!("{HEAD}{}{LIGHT}{spheres}", camera_at(t));
                    fs::write(d.join("still.toml"), still).unwrap();
                    let mut args = vec![
                        "render",
                        "still.toml",
                        "-o",
                        "still.png",
                        "--kernel",
                        kernel,
                        "--threads",
                        "1",
                    ];
                    args.extend(extra);
                    succeeds(d, &args);
                    let expected = &decode_frames(&d.join("still.png"))[0];
                    assert_eq!(frame.2, channels);
                    assert!(
                        frame == expected,
                        "{kernel} {extra:?} frame {k} (t = {t}) differs from render"
                    );
                }
                // The frames are not all alike: the camera moved.
                assert!(frames[0].3 != frames[4].3, "the camera did not move");
            }
        }
    }
}

#[test]
fn a_folder_gets_numbered_frames_equal_to_the_apngs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = format!(
        "{HEAD}{}{LIGHT}{GREY_SPHERES}{KEYS}",
        camera([0.0; 3], 9.0, 0.0, 0.0)
    );
    fs::write(d.join("path.toml"), scene).unwrap();
    succeeds(
        d,
        &[
            "animate",
            "path.toml",
            "-o",
            "anim.png",
            "--fps",
            "4",
            "--seconds",
            "1.25",
        ],
    );
    let run = succeeds(
        d,
        &[
            "animate",
            "path.toml",
            "-o",
            "frames/",
            "--fps",
            "4",
            "--seconds",
            "1.25",
        ],
    );
    assert!(
        run.stdout.starts_with("wrote frames/ (5 frames"),
        "{}",
        run.stdout
    );
    let apng = decode_frames(&d.join("anim.png"));
    let mut names: Vec<String> = fs::read_dir(d.join("frames"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "frame-0001.png",
            "frame-0002.png",
            "frame-0003.png",
            "frame-0004.png",
            "frame-0005.png"
        ]
    );
    for (name, frame) in names.iter().zip(&apng) {
        assert_eq!(
            &decode_frames(&d.join("frames").join(name))[0],
            frame,
            "{name}"
        );
    }
    // An existing empty folder is filled too; a full one is refused.
    fs::create_dir(d.join("empty")).unwrap();
    succeeds(d, &["animate", "path.toml", "-o", "empty", "--frames", "2"]);
    assert_eq!(fs::read_dir(d.join("empty")).unwrap().count(), 2);
    fails(
        d,
        &["animate", "path.toml", "-o", "frames/", "--frames", "2"],
        &["cannot write `frames/`", "not empty"],
    );
}

#[test]
fn the_report_preset_shows_figures_one_to_six_in_turn() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = succeeds(d, &["animate", "report", "-o", "report.png"]);
    assert!(
        run.stdout.contains("240 frames of 200x200 at 30 fps"),
        "{}",
        run.stdout
    );
    let frames = decode_frames(&d.join("report.png"));
    assert_eq!(frames.len(), 240);
    // Figure n is on screen from frame 45 (n - 1) (1.5 s apart) for half a second.
    for n in 1..=6 {
        let name = format!("fig{n}");
        let text = succeeds(d, &["scene", &name]).stdout;
        fs::write(d.join("fig.toml"), text).unwrap();
        succeeds(d, &["render", "fig.toml", "-o", "fig.png"]);
        let figure = &decode_frames(&d.join("fig.png"))[0];
        for k in [45 * (n - 1), 45 * (n - 1) + 14] {
            let frame = &frames[k];
            let differing = frame
                .3
                .iter()
                .zip(&figure.3)
                .filter(|(a, b)| a != b)
                .count();
            // Fig 1 is seen with the eye moved instead of the sphere: the
            // same picture up to float rounding in a few pixels.
            let allowed = if n == 1 { frame.3.len() / 1000 } else { 0 };
            assert!(
                differing <= allowed,
                "{name} at frame {k}: {differing} pixels differ"
            );
        }
    }
}

#[test]
fn the_orbit_preset_circles_the_gallery_and_says_what_it_took() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = succeeds(d, &["animate", "orbit", "-o", "orbit.png", "--fps", "2"]);
    assert!(
        run.stdout.contains("16 frames of 480x300 at 2 fps, APNG"),
        "{}",
        run.stdout
    );
    assert!(
        run.stdout.contains("render") && run.stdout.contains("encode"),
        "{}",
        run.stdout
    );
    let frames = decode_frames(&d.join("orbit.png"));
    assert_eq!(frames.len(), 16);
    // The first frame is the gallery seen from its own eye, turned to look
    // at the orbit's centre (0, 0, 270), 450 ahead and 45 below the eye.
    let gallery = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/gallery.toml");
    let text = fs::read_to_string(gallery).unwrap();
    let tilt = (-45.0f64).atan2(450.0).to_degrees() as f32;
    let text = text.replace("tilt = -8.0", &format!("tilt = {tilt:?}"));
    fs::write(d.join("start.toml"), text).unwrap();
    succeeds(d, &["render", "start.toml", "-o", "start.png"]);
    assert!(
        frames[0] == decode_frames(&d.join("start.png"))[0],
        "frame 0 differs"
    );
    assert!(frames[4].3 != frames[0].3, "the camera did not move");
    // Not on a terminal: no progress bar, nothing on stderr.
    assert_eq!(run.stderr, "");
}

#[test]
fn render_ignores_the_path_and_still_checks_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cam = camera([0.0, 0.0, -20.0], 30.0, 0.0, 0.0);
    fs::write(
        d.join("a.toml"),
        format!("{HEAD}{cam}{LIGHT}{GREY_SPHERES}{KEYS}"),
    )
    .unwrap();
    fs::write(
        d.join("b.toml"),
        format!("{HEAD}{cam}{LIGHT}{GREY_SPHERES}"),
    )
    .unwrap();
    succeeds(d, &["render", "a.toml", "-o", "a.png"]);
    succeeds(d, &["render", "b.toml", "-o", "b.png"]);
    assert_eq!(
        fs::read(d.join("a.png")).unwrap(),
        fs::read(d.join("b.png")).unwrap()
    );
    let bad = format!("{HEAD}{cam}{LIGHT}{GREY_SPHERES}[[camera_path.key]]\ntime = 0\n");
    fs::write(d.join("bad.toml"), bad).unwrap();
    fails(
        d,
        &["render", "bad.toml", "-o", "bad.png"],
        &["bad.toml: camera_path.key[0]: sets none of eye, pan, tilt, focal_length"],
    );
}

#[test]
fn bad_input_is_one_line_with_no_file_and_no_folder() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cam = camera([0.0, 0.0, -20.0], 30.0, 0.0, 0.0);
    let base = format!("{HEAD}{cam}{LIGHT}{GREY_SPHERES}");
    fs::write(d.join("path.toml"), format!("{base}{KEYS}")).unwrap();
    fs::write(d.join("still.toml"), &base).unwrap();
    let key = |t: &str| format!("[[camera_path.key]]\ntime = {t}\npan = 1.0\n");
    fs::write(
        d.join("times.toml"),
        format!("{base}{}{}{}", key("0"), key("2"), key("2")),
    )
    .unwrap();
    fs::write(
        d.join("back.toml"),
        format!("{base}{}{}", key("1"), key("0.5")),
    )
    .unwrap();
    fs::write(
        d.join("empty.toml"),
        format!("{base}{}[[camera_path.key]]\ntime = 3\n", key("0")),
    )
    .unwrap();
    fs::write(
        d.join("typo.toml"),
        format!("{base}[[camera_path.key]]\ntime = 0\npna = 3\n"),
    )
    .unwrap();
    for out in ["out.png", "frames/"] {
        let args = |extra: &[&'static str]| {
            let mut a = vec!["animate"];
            a.extend_from_slice(extra);
            a.extend(["-o", out]);
            a
        };
        fails(
            d,
            &args(&["path.toml", "--frames", "0"]),
            &["--frames", "must be an integer in 1..=100000"],
        );
        fails(
            d,
            &args(&["path.toml", "--fps", "-5"]),
            &["--fps", "must be a positive number"],
        );
        fails(d, &args(&["path.toml", "--fps", "0"]), &["--fps"]);
        fails(d, &args(&["path.toml", "--fps", "nan"]), &["--fps"]);
        fails(
            d,
            &args(&["path.toml", "--seconds", "-1"]),
            &["--seconds", "positive"],
        );
        fails(
            d,
            &args(&["path.toml", "--seconds", "1", "--frames", "3"]),
            &["cannot be used with"],
        );
        fails(
            d,
            &args(&["times.toml"]),
            &[
                "times.toml: camera_path.key[2].time = 2: must be greater than the previous key's time (2)",
            ],
        );
        fails(d, &args(&["back.toml"]), &["camera_path.key[1].time = 0.5"]);
        fails(
            d,
            &args(&["empty.toml"]),
            &["camera_path.key[1]: sets none of"],
        );
        fails(
            d,
            &args(&["typo.toml"]),
            &["camera_path.key[0].pna: unknown field"],
        );
        fails(
            d,
            &args(&["spin"]),
            &["unknown animation preset `spin`", "report and orbit"],
        );
        fails(
            d,
            &args(&["still.toml"]),
            &["still.toml: has no [camera_path]"],
        );
        fails(
            d,
            &args(&["nofile.toml"]),
            &["cannot read scene file `nofile.toml`"],
        );
        fails(
            d,
            &args(&["path.toml", "--tone", "normalize"]),
            &["--tone normalize does not apply to animations", "flicker"],
        );
        fails(d, &args(&["orbit", "--scale", "0.001"]), &["--scale 0.001"]);
    }
    fails(
        d,
        &["animate", "orbit", "-o", "out.gif"],
        &["use a .png file"],
    );
    fails(
        d,
        &["animate", "orbit", "-o", "nodir/out.png"],
        &["directory `nodir` does not exist"],
    );
    fails(
        d,
        &["animate", "orbit", "-o", "nodir/frames/"],
        &["directory `nodir` does not exist"],
    );
}

#[test]
fn paths_that_leave_f32s_range_are_refused_before_any_frame() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cam = camera([0.0, 0.0, -20.0], 30.0, 0.0, 0.0);
    let base = format!("{HEAD}{cam}{LIGHT}{GREY_SPHERES}");
    let step =
        |key: &str, value: &str| format!("[[camera_path.move]]\nseconds = 1.0\n{key} = {value}\n");
    let cases = [
        (
            "track.toml",
            format!(
                "{base}{}{}",
                step("track", "[3e38, 0.0, 0.0]"),
                step("track", "[3e38, 0.0, 0.0]")
            ),
            "camera_path.move[1].track: moves the eye beyond f32's range",
        ),
        (
            "pan.toml",
            format!("{base}{}{}", step("pan", "3e38"), step("pan", "3e38")),
            "camera_path.move[1].pan: turns the pan beyond f32's range",
        ),
        (
            "turns.toml",
            format!(
                "{base}[camera_path.orbit]\ncenter = [0.0, 0.0, 40.0]\nradius = 60.0\n\
                 turns = 3e38\nseconds = 2.0\n"
            ),
            "camera_path.orbit.turns = 3e38: start + 360 * turns is beyond f32's range",
        ),
        (
            "lens.toml",
            format!("{base}[[camera_path.key]]\ntime = 0.0\nfocal_length = 1e-50\n"),
            "camera_path.key[0].focal_length = 1e-50: rounds to 0 in a 32-bit float (the smallest is 1e-45)",
        ),
    ];
    // An APNG the failure must leave as it was (it once replaced it with
    // the frames rendered before the bad one).
    fs::write(d.join("keep.png"), b"precious").unwrap();
    for (name, text, needle) in cases {
        fs::write(d.join(name), text).unwrap();
        fails(
            d,
            &["animate", name, "-o", "keep.png", "--fps", "2"],
            &[needle],
        );
        assert_eq!(fs::read(d.join("keep.png")).unwrap(), b"precious");
    }
}
