//! `spherecast view`, run for real in a virtual X display: key presses
//! move the camera as the README says, and the window shows exactly what
//! `spherecast render` makes of the camera the view prints (P).
//!
//! It needs Xvfb, xdotool and ImageMagick's `import` (Debian: `xvfb
//! xdotool imagemagick`), so it is ignored by a plain `cargo test`; CI
//! runs it with `cargo test -p spherecast --test live -- --include-ignored`.
#![cfg(feature = "view")]

use std::fs;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::sync::mpsc::{Receiver, channel};
use std::thread;
use std::time::{Duration, Instant};

/// Kills a child process when dropped, so a failed test leaves no X
/// server or window behind.
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// One X server and window at a time: the tests would otherwise race for
/// a display number and find each other's windows.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// Starts Xvfb on the first free display number from 90; returns it.
fn start_xvfb() -> (Killed, String) {
    for n in 90..200 {
        let socket = PathBuf::from(format!("/tmp/.X11-unix/X{n}"));
        let lock = PathBuf::from(format!("/tmp/.X{n}-lock"));
        if socket.exists() || lock.exists() {
            continue;
        }
        let child = Command::new("Xvfb")
            .args([
                &format!(":{n}"),
                "-screen",
                "0",
                "640x480x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb runs (apt-get install xvfb)");
        let server = Killed(child);
        let start = Instant::now();
        while !socket.exists() {
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "Xvfb :{n} did not start"
            );
            thread::sleep(Duration::from_millis(50));
        }
        return (server, format!(":{n}"));
    }
    panic!("no free X display number");
}

fn run(program: &str, args: &[&str], display: &str) -> String {
    let out = Command::new(program)
        .args(args)
        .env("DISPLAY", display)
        .output()
        .unwrap_or_else(|e| panic!("{program} runs: {e}"));
    assert!(
        out.status.success(),
        "{program} {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Presses Escape: the window closes, so xdotool may fail to send the
/// key's release to it; that is no failure.
fn quit(window: &str, display: &str) {
    let _ = Command::new("xdotool")
        .args(["key", "--window", window, "Escape"])
        .env("DISPLAY", display)
        .output();
}

/// The lines the view prints, as they come.
fn lines(stdout: std::process::ChildStdout) -> Receiver<String> {
    let (tx, rx) = channel();
    thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            let Ok(line) = line else { break };
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    rx
}

/// Starts `spherecast view scene.toml` in `dir` on `display` (one thread,
/// quitting after 120 s) and waits for its window: the running view,
/// killed when dropped, the lines it prints and the window's id.
fn open_view(dir: &Path, display: &str) -> (Killed, Receiver<String>, String) {
    let mut view = Command::new(env!("CARGO_BIN_EXE_spherecast"))
        .args([
            "view",
            "scene.toml",
            "--threads",
            "1",
            "--quit-after",
            "120",
        ])
        .current_dir(dir)
        .env("DISPLAY", display)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let stdout = view.stdout.take().unwrap();
    let view = Killed(view);
    let rx = lines(stdout);
    let window = run(
        "timeout",
        &[
            "30",
            "xdotool",
            "search",
            "--sync",
            "--name",
            "^spherecast view",
        ],
        display,
    );
    let window = window.lines().next().expect("the window opens").to_owned();
    (view, rx, window)
}

/// The next `[camera]` table the view prints (after P).
fn printed_camera(rx: &Receiver<String>) -> String {
    let mut table = String::new();
    loop {
        let line = rx
            .recv_timeout(Duration::from_secs(60))
            .expect("the view prints the camera");
        if line.is_empty() && !table.is_empty() {
            return table;
        }
        if !line.is_empty() {
            table.push_str(&line);
            table.push('\n');
        }
    }
}

/// A PNG's pixels as RGB triples (grey expanded).
fn rgb_pixels(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let mut decoder = png::Decoder::new(BufReader::new(fs::File::open(path).unwrap()));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    let pixels = match info.color_type {
        png::ColorType::Grayscale => buf.iter().map(|&g| [g, g, g]).collect(),
        png::ColorType::GrayscaleAlpha => buf.chunks_exact(2).map(|p| [p[0]; 3]).collect(),
        png::ColorType::Rgb => buf.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect(),
        png::ColorType::Rgba => buf.chunks_exact(4).map(|p| [p[0], p[1], p[2]]).collect(),
        other => panic!("{other:?}"),
    };
    (info.width, info.height, pixels)
}

/// The centre of the pixels that are not background (the sphere, lit or
/// in shadow).
fn centroid(pixels: &[[u8; 3]], width: u32, background: u8) -> (f64, f64) {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
    for (i, p) in pixels.iter().enumerate() {
        if p[0].abs_diff(background) > 10 {
            sx += (i % width as usize) as f64;
            sy += (i / width as usize) as f64;
            n += 1.0;
        }
    }
    assert!(n > 50.0, "the sphere is in view");
    (sx / n, sy / n)
}

const SCENE: &str = "\
[image]\nwidth = 160\nheight = 120\nambient = 0.3\n\n\
[camera]\neye = [0.0, 0.0, -50.0]\nfocal_length = 120.0\n\n\
[light]\ndirection = [-1.0, -2.0, -1.5]\n\n\
[[sphere]]\ncenter = [0.0, 0.0, 100.0]\nradius = 25.0\nalbedo = 1.0\nspecular = 0.5\nshininess = 10.0\n";

#[test]
#[ignore = "needs Xvfb, xdotool and ImageMagick's import: run with --include-ignored"]
fn keys_move_the_camera_and_the_window_shows_the_render_of_the_printed_camera() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::write(d.join("scene.toml"), SCENE).unwrap();
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|p| p.into_inner());
    let (_xvfb, display) = start_xvfb();
    let (_view, rx, window) = open_view(d, &display);
    let key = |keys: &[&str]| {
        let mut args = vec!["key", "--window", window.as_str(), "--delay", "50"];
        args.extend_from_slice(keys);
        run("xdotool", &args, &display);
    };
    // Shows the window at `camera` exactly as `render` renders it; returns
    // the sphere's centre in the picture.
    let check = |name: &str, camera: &str| -> (f64, f64) {
        // The camera is printed after the frame is on screen; give the
        // server a moment to have it all.
        thread::sleep(Duration::from_millis(500));
        let shot = d.join(format!("{name}-window.png"));
        run(
            "import",
            &["-window", &window, &format!("png24:{}", shot.display())],
            &display,
        );
        let at = SCENE.find("[camera]").unwrap();
        let end = at + SCENE[at..].find("\n\n").unwrap() + 1;
        let mut text = SCENE.to_owned();
        text.replace_range(at..end, camera);
        fs::write(d.join(format!("{name}.toml")), text).unwrap();
        let png = d.join(format!("{name}.png"));
        let status = Command::new(env!("CARGO_BIN_EXE_spherecast"))
            .args([
                "render",
                &format!("{name}.toml"),
                "-o",
                png.to_str().unwrap(),
            ])
            .current_dir(d)
            .output()
            .unwrap();
        assert!(
            status.status.success(),
            "{}",
            String::from_utf8_lossy(&status.stderr)
        );
        let (w, h, shown) = rgb_pixels(&shot);
        let (rw, rh, rendered) = rgb_pixels(&png);
        assert_eq!((w, h), (rw, rh), "{name}: window size");
        let differing = shown.iter().zip(&rendered).filter(|(a, b)| a != b).count();
        assert_eq!(
            differing, 0,
            "{name}: {differing} pixels differ from render"
        );
        // The background level: the top-left corner is sky.
        centroid(&shown, w, shown[0][0])
    };
    key(&["p"]);
    let start = printed_camera(&rx);
    assert!(
        start.contains("pan = 0.0\n") && start.contains("tilt = 0.0\n"),
        "{start}"
    );
    let (x0, y0) = check("start", &start);
    assert!(
        (x0 - 80.0).abs() < 3.0 && (y0 - 60.0).abs() < 3.0,
        "({x0}, {y0})"
    );

    // Two presses of Right pan 10 degrees right: the sphere moves left,
    // by about f tan(10 degrees) = 21 pixels, and no higher or lower.
    key(&["Right", "Right", "p"]);
    let panned = printed_camera(&rx);
    assert!(panned.contains("pan = 10.0\n"), "{panned}");
    let (x1, y1) = check("panned", &panned);
    assert!(x0 - x1 > 15.0 && x0 - x1 < 27.0, "x {x0} -> {x1}");
    assert!((y1 - y0).abs() < 2.0, "y {y0} -> {y1}");

    // Up tilts 5 degrees up: the sphere moves down. R tracks up (-y):
    // the sphere moves further down. + zooms in.
    key(&["Up", "r", "plus", "p"]);
    let moved = printed_camera(&rx);
    assert!(moved.contains("tilt = 5.0\n"), "{moved}");
    assert!(!moved.contains("eye = [0.0, 0.0, -50.0]"), "{moved}");
    assert!(!moved.contains("focal_length = 120.0\n"), "{moved}");
    let (_, y2) = check("moved", &moved);
    assert!(y2 - y1 > 10.0, "y {y1} -> {y2}");
    quit(&window, &display);
}

#[test]
#[ignore = "needs Xvfb, xdotool and ImageMagick's import: run with --include-ignored"]
fn a_scene_with_a_camera_path_plays_until_space_pauses_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Pans from -20 to 20 degrees and back, over and over.
    let path = "\n[[camera_path.key]]\ntime = 0.0\npan = -20.0\n\
                [[camera_path.key]]\ntime = 1.0\npan = 20.0\n\
                [[camera_path.key]]\ntime = 2.0\npan = -20.0\n";
    fs::write(d.join("scene.toml"), format!("{SCENE}{path}")).unwrap();
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|p| p.into_inner());
    let (_xvfb, display) = start_xvfb();
    let (_view, rx, window) = open_view(d, &display);
    let key = |k: &str| run("xdotool", &["key", "--window", &window, k], &display);
    let pan = |table: &str| -> f32 {
        let line = table.lines().find(|l| l.starts_with("pan = ")).unwrap();
        line["pan = ".len()..].parse().unwrap()
    };
    // Playing: the printed pan changes from one moment to the next, and
    // stays within the keys' range.
    key("p");
    let first = pan(&printed_camera(&rx));
    thread::sleep(Duration::from_millis(400));
    key("p");
    let second = pan(&printed_camera(&rx));
    assert!(first != second, "the path does not play: pan {first} twice");
    assert!((-20.0..=20.0).contains(&first) && (-20.0..=20.0).contains(&second));
    // Paused: the camera stays, and the window with it.
    key("space");
    thread::sleep(Duration::from_millis(300));
    key("p");
    let paused = printed_camera(&rx);
    let shot = |name: &str| {
        let file = d.join(name);
        run(
            "import",
            &["-window", &window, &format!("png24:{}", file.display())],
            &display,
        );
        rgb_pixels(&file).2
    };
    thread::sleep(Duration::from_millis(300));
    let a = shot("a.png");
    thread::sleep(Duration::from_millis(400));
    key("p");
    assert_eq!(printed_camera(&rx), paused, "paused, yet the camera moved");
    let b = shot("b.png");
    assert!(a == b, "paused, yet the window changed");
    quit(&window, &display);
}
