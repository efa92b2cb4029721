//! The firmware example's frames (`draw_frame` into
//! embedded-graphics-simulator's display, saved as the simulator's output
//! images without a window) are the host's render of the same camera, as
//! a 240 x 240 RGB565 display shows it. Needs the `simulator` feature
//! (and so SDL2 to build): `cargo test -p spherecast --features simulator
//! --test simulator`.

use std::fs;
use std::path::Path;

use spherecast::animate::{self, Settings};
use spherecast::render::Threads;
use spherecast::simulator::{self, SIZE};
use spherecast::view::View;
use spherecast_core::{HitMode, Kernel};

fn rgb(path: &Path) -> Vec<[u8; 3]> {
    let decoder = png::Decoder::new(std::io::BufReader::new(fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (SIZE, SIZE));
    let step = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => panic!("{other:?}"),
    };
    buf[..info.buffer_size()]
        .chunks_exact(step)
        .map(|p| [p[0], p[1], p[2]])
        .collect()
}

#[test]
fn the_simulators_frames_are_the_host_render_as_the_display_shows_it() {
    let dir = tempfile::tempdir().unwrap();
    let animation = simulator::display_orbit().unwrap();
    let (fps, frames) = (2.0, 6);
    let times = simulator::write_pngs(&animation, fps, frames, dir.path()).unwrap();
    assert_eq!(times.len(), frames);
    let threads = Threads::new(1).unwrap();
    let settings = Settings {
        kernel: Kernel::Simd,
        hit: HitMode::Near,
        encoding: simulator::ENCODING,
        samples: None,
        threads: &threads,
        compression: png::Compression::Fast,
        view: View::default(),
        fps,
        frames,
    };
    let mut previous: Option<Vec<[u8; 3]>> = None;
    for index in 0..frames {
        let shown = rgb(&dir.path().join(animate::frame_name(index, frames)));
        let host = animate::render_frame(&animation, &settings, index).unwrap();
        assert_eq!(host.size, (SIZE, SIZE));
        // The gallery is a colour scene: three samples per pixel (a grey
        // one would have one).
        let expected: Vec<[u8; 3]> = if host.rgb {
            host.samples
                .chunks_exact(3)
                .map(|c| simulator::as_displayed([c[0], c[1], c[2]]))
                .collect()
        } else {
            host.samples
                .iter()
                .map(|&g| simulator::as_displayed([g, g, g]))
                .collect()
        };
        let differing = shown.iter().zip(&expected).filter(|(a, b)| a != b).count();
        assert_eq!(differing, 0, "frame {index}: {differing} pixels differ");
        if let Some(previous) = &previous {
            assert!(previous != &shown, "frame {index} did not move");
        }
        previous = Some(shown);
    }
}
