//! The SIMD kernel against the scalar reference, pixel by pixel: on the
//! ten figures and on 1,000 random valid scenes (`spherecast-testkit`'s
//! off-grid scenes from a fixed seed, so every run sees the same scenes;
//! widths are mostly not multiples of 8).
//!
//! What must agree, and why some pixels are exempt:
//!
//! - **Hit or miss** (a miss is exactly the background `A`) must be the
//!   same on every pixel, except where a ray grazes a silhouette: there
//!   `disc` is within rounding of 0 and the two kernels' different (but
//!   equally valid) rounding may fall on different sides. Such a flip is
//!   accepted only on a pixel that lies on the boundary of the hit region
//!   in one of the two images (an 8-neighbour has the other status).
//! - **Brightness** within `1e-4 * white`, except on a discontinuity of
//!   the reference image: a shadow edge, an occlusion edge between two
//!   spheres or a silhouette, where a grazing shadow or primary ray may
//!   flip. A pixel is exempt only if some 8-neighbour in the scalar image
//!   differs from it by at least half the kernels' difference at it, i.e.
//!   the difference is the size of a real jump next to it.
//! - **8-bit output** within 1 level on every pixel that is not exempt.
//!
//! Exemptions must stay rare: at most 1% of the pixels of any image (or
//! four, in an image of fewer than 400 pixels), 0.5% over all images, and
//! the worst cases are printed (`cargo test -p spherecast-core --test
//! equivalence -- --nocapture`).

use proptest::test_runner::TestCaseError;
use spherecast_core::{FIGURES, Frame, HitMode, Kernel, Scene, ToneMap, figure};
use spherecast_testkit::compare::close;
use spherecast_testkit::scenes::{CAPACITY as N, off_grid_case, seeded_runner};
use std::cell::RefCell;

/// What one scene's comparison found.
#[derive(Debug, Default, Clone, Copy)]
struct Comparison {
    pixels: usize,
    /// Largest |B_simd - B_scalar| / white over non-exempt pixels.
    worst_relative: f32,
    /// Largest 8-bit difference over non-exempt pixels.
    worst_level: u8,
    /// Hit/miss flips (all on silhouettes, or the comparison fails).
    flips: usize,
    /// Brightness differences above tolerance, all on discontinuities.
    edge_exemptions: usize,
}

fn render_both(scene: &Scene<N>, hit: HitMode) -> (Frame<N>, Vec<f32>, Vec<f32>) {
    let frame = Frame::new(scene, hit).expect("valid scene");
    let mut scalar = vec![0.0; frame.pixel_count()];
    let mut simd = vec![0.0; frame.pixel_count()];
    frame.render(Kernel::Scalar, &mut scalar).unwrap();
    frame.render(Kernel::Simd, &mut simd).unwrap();
    (frame, scalar, simd)
}

fn neighbours(k: usize, w: usize, h: usize) -> impl Iterator<Item = usize> {
    let (x, y) = ((k % w) as i64, (k / w) as i64);
    (-1..=1)
        .flat_map(move |dy| (-1..=1).map(move |dx| (x + dx, y + dy)))
        .filter(move |&(nx, ny)| {
            (nx, ny) != (x, y) && nx >= 0 && ny >= 0 && nx < w as i64 && ny < h as i64
        })
        .map(move |(nx, ny)| ny as usize * w + nx as usize)
}

/// Compares the two kernels' images of `frame`; `Err` says which pixel
/// broke which rule.
fn compare(frame: &Frame<N>, scalar: &[f32], simd: &[f32]) -> Result<Comparison, String> {
    let (w, h) = (frame.width() as usize, frame.height() as usize);
    let a = frame.background();
    let white = frame.white();
    let tone = ToneMap::bound(white);
    let mut c = Comparison {
        pixels: w * h,
        ..Comparison::default()
    };
    for k in 0..w * h {
        let (bs, bv) = (scalar[k], simd[k]);
        if !bs.is_finite() || !bv.is_finite() {
            return Err(format!("pixel {k}: scalar {bs}, simd {bv}"));
        }
        let (hit_s, hit_v) = (bs != a, bv != a);
        if hit_s != hit_v {
            let on_silhouette = |image: &[f32]| {
                let here = image[k] != a;
                neighbours(k, w, h).any(|n| (image[n] != a) != here)
            };
            if !(on_silhouette(scalar) || on_silhouette(simd)) {
                return Err(format!(
                    "pixel ({}, {}): hit/miss differs off any silhouette (scalar {bs}, simd {bv})",
                    k % w,
                    k / w
                ));
            }
            c.flips += 1;
            continue;
        }
        let diff = (bs - bv).abs();
        let Err(apart) = close(bv, bs, 1e-4 * white) else {
            c.worst_relative = c.worst_relative.max(diff / white);
            let (ls, lv) = (tone.to_u8(bs), tone.to_u8(bv));
            if let Err(e) = close(lv, ls, 1) {
                return Err(format!(
                    "pixel ({}, {}): simd level vs scalar level {e}",
                    k % w,
                    k / w
                ));
            }
            c.worst_level = c.worst_level.max(ls.abs_diff(lv));
            continue;
        };
        let on_edge = neighbours(k, w, h).any(|n| (scalar[n] - bs).abs() >= diff / 2.0);
        if !on_edge {
            return Err(format!(
                "pixel ({}, {}): simd vs scalar {apart} (white {white}), on no edge",
                k % w,
                k / w,
            ));
        }
        c.edge_exemptions += 1;
    }
    // One percent of the pixels; in an image of a few dozen pixels one
    // sphere's silhouette crossing a row or column twice is already more,
    // so small images may have up to four.
    let exempt = c.flips + c.edge_exemptions;
    if exempt > (c.pixels / 100).max(4) {
        return Err(format!("{exempt} of {} pixels exempt: {c:?}", c.pixels));
    }
    Ok(c)
}

#[test]
fn ten_figures_agree() {
    for n in FIGURES {
        for hit in [HitMode::Near, HitMode::Far] {
            let scene = figure::<N>(n).unwrap();
            let (frame, scalar, simd) = render_both(&scene, hit);
            let c =
                compare(&frame, &scalar, &simd).unwrap_or_else(|e| panic!("fig {n} {hit:?}: {e}"));
            println!("fig {n:2} {hit:?}: {c:?}");
            // The figures have no cast shadows and few silhouette pixels.
            assert!(c.flips + c.edge_exemptions <= 4, "fig {n} {hit:?}: {c:?}");
        }
    }
}

#[test]
fn figures_agree_at_odd_sizes() {
    // Same framing, widths that leave a partial lane group.
    for (n, width) in [(1, 203), (3, 77), (8, 131), (10, 9)] {
        let mut scene = figure::<N>(n).unwrap();
        scene.camera.focal_length *= width as f32 / 200.0;
        scene.camera.width = width;
        scene.camera.height = width / 2 + 1;
        let (frame, scalar, simd) = render_both(&scene, HitMode::Near);
        compare(&frame, &scalar, &simd).unwrap_or_else(|e| panic!("fig {n} at {width}: {e}"));
    }
}

#[test]
fn thousand_random_scenes_agree() {
    // A fixed seed: the same thousand scenes on every run and machine.
    let mut runner = seeded_runner(1000, 7);
    let totals = RefCell::new((Comparison::default(), 0usize, 0usize));
    runner
        .run(&off_grid_case(), |case| {
            let (scene, hit) = (case.scene, case.hit);
            let (frame, scalar, simd) = render_both(&scene, hit);
            let c = compare(&frame, &scalar, &simd).map_err(TestCaseError::fail)?;
            let mut t = totals.borrow_mut();
            t.0.pixels += c.pixels;
            t.0.worst_relative = t.0.worst_relative.max(c.worst_relative);
            t.0.worst_level = t.0.worst_level.max(c.worst_level);
            t.0.flips += c.flips;
            t.0.edge_exemptions += c.edge_exemptions;
            t.1 += 1;
            t.2 += usize::from(scene.camera.width % 8 != 0);
            Ok(())
        })
        .unwrap();
    let (c, scenes, odd) = totals.into_inner();
    println!("{scenes} random scenes ({odd} with width not a multiple of 8): {c:?}");
    // Every case ran through the comparison (a vacuous run must fail).
    assert_eq!(scenes, 1000);
    // The generator's widths are 1, 7, 8, 9 or 1..=40 with equal weight:
    // a multiple of 8 with probability 0.225, so about 775 odd widths
    // (784 with this seed).
    assert!(odd > 700, "{odd}");
    // Over all scenes, exemptions stay below 0.5% of the pixels.
    assert!((c.flips + c.edge_exemptions) * 200 < c.pixels, "{c:?}");
}
