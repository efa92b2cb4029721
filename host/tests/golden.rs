//! The report's ten figures against the golden PNGs in `tests/golden/`,
//! which were rendered by the scalar kernel (the reference; see
//! `tests/golden/README.md`). The scalar kernel must reproduce them
//! exactly; the SIMD kernel may differ by one level where its different
//! (but equally valid) float operations round the other way.

use std::path::PathBuf;

use spherecast::render::{self, Threads};
use spherecast::{HostFrame, preset};
use spherecast_core::{HitMode, Kernel, Tone};

fn golden(n: u32) -> Vec<u8> {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../tests/golden/fig{n}.png"));
    let file = std::fs::File::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let decoder = png::Decoder::new(std::io::BufReader::new(file));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (200, 200), "fig{n}");
    assert_eq!(info.color_type, png::ColorType::Grayscale);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    buf
}

fn render(n: u32, kernel: Kernel) -> Vec<u8> {
    let scene = preset::preset(&format!("fig{n}")).unwrap();
    let frame = HostFrame::new(&scene, HitMode::Near).unwrap();
    let threads = Threads::new(2).unwrap();
    let brightness = render::render(&frame, kernel, &threads).unwrap();
    render::to_u8(
        &render::tone_map(&frame, Tone::Bound, &brightness),
        &brightness,
    )
}

#[test]
fn the_scalar_kernel_reproduces_the_golden_figures_exactly() {
    for n in 1..=10 {
        let (want, got) = (golden(n), render(n, Kernel::Scalar));
        let wrong = want.iter().zip(&got).filter(|(a, b)| a != b).count();
        assert_eq!(
            wrong, 0,
            "fig{n}: {wrong} pixels differ from the golden image"
        );
    }
}

#[test]
fn the_simd_kernel_is_within_one_level_of_the_golden_figures() {
    for n in 1..=10 {
        let (want, got) = (golden(n), render(n, Kernel::Simd));
        for (k, (&a, &b)) in want.iter().zip(&got).enumerate() {
            assert!(
                a.abs_diff(b) <= 1,
                "fig{n} pixel ({}, {}): golden {a}, simd {b}",
                k % 200,
                k / 200
            );
        }
    }
}

#[test]
fn the_golden_figures_show_what_model_md_says() {
    // Figs 7 to 10: no visible point is lit, so a flat disc of k*A = 0.45
    // on the background A = 0.9, white = k*A + a = 6.45: levels 18 and 36.
    for n in 7..=10 {
        let levels: std::collections::BTreeSet<u8> = golden(n).into_iter().collect();
        assert_eq!(levels.into_iter().collect::<Vec<_>>(), [18, 36], "fig{n}");
    }
    // Fig 9 is the same scene as fig 8.
    assert_eq!(golden(8), golden(9));
    // Fig 1 is lit from below (light toward +y, y down): its brightest
    // pixel lies below the sphere's centre, near (109, 109).
    let fig1 = golden(1);
    let brightest = (0..fig1.len()).max_by_key(|&k| fig1[k]).unwrap();
    assert!(brightest / 200 > 109, "brightest row {}", brightest / 200);
}
