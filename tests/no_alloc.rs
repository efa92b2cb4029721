//! Rendering allocates nothing, on the host too: a counting global
//! allocator watches every render call of every figure and of a
//! 256-sphere scene, with both kernels, both hit modes and both tones.
//!
//! The counter only counts allocations made on the thread that switched
//! counting on, so the test harness's other threads (and its output) do not
//! disturb it.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use spherecast_core::{
    Camera, FIGURES, Frame, HitMode, Kernel, Material, Scene, Sphere, Tone, Vec3, figure,
};

struct Counting;

thread_local! {
    // Per thread, so that tests running in parallel do not count each
    // other; `const` initialisation, so that using them never allocates.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    // `try_with`: during thread teardown the slots may be gone.
    if COUNTING.try_with(Cell::get).unwrap_or(false) {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
    }
}

// SAFETY: every call is forwarded unchanged to the system allocator; the
// counter only adds a thread-local increment.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: the caller upholds `GlobalAlloc::alloc`'s contract.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: as for `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        // SAFETY: as for `alloc`; `ptr` came from this allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        note();
        // SAFETY: `ptr` came from this allocator with `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Runs `f` with counting on and returns how many allocator calls it made.
fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.with(Cell::get) - before
}

/// Buffers for every render call of a `width x height` frame, allocated
/// before counting starts.
struct Buffers {
    f32s: Vec<f32>,
    u8s: Vec<u8>,
    u16s: Vec<u16>,
    row: Vec<f32>,
    row_u8: Vec<u8>,
    row_u16: Vec<u16>,
}

impl Buffers {
    fn new(width: u32, height: u32) -> Self {
        let (w, n) = (width as usize, width as usize * height as usize);
        Self {
            f32s: vec![0.0; n],
            u8s: vec![0; n],
            u16s: vec![0; n],
            row: vec![0.0; w],
            row_u8: vec![0; w],
            row_u16: vec![0; w],
        }
    }
}

/// Prepares `scene` and renders it through every call with both kernels
/// and hit modes, asserting that none of it allocates; `what` names it.
fn assert_renders_without_allocating<const N: usize>(scene: &Scene<N>, what: &str) {
    let mut b = Buffers::new(scene.camera.width, scene.camera.height);
    for hit in [HitMode::Near, HitMode::Far] {
        let mut frame = None;
        let n = allocations_in(|| frame = Some(Frame::new(scene, hit)));
        assert_eq!(n, 0, "{what} {hit:?}: Frame::new allocated");
        let frame = frame.unwrap().expect("valid scene");
        for kernel in Kernel::ALL {
            let n = allocations_in(|| {
                frame.render(kernel, &mut b.f32s).unwrap();
                for j in 0..frame.height() {
                    frame.render_row(kernel, j, &mut b.row).unwrap();
                    frame.render_row_u8(kernel, j, &mut b.row_u8).unwrap();
                    frame.render_row_u16(kernel, j, &mut b.row_u16).unwrap();
                }
                for tone in [Tone::Bound, Tone::Normalize] {
                    frame.render_u8(kernel, tone, &mut b.u8s).unwrap();
                    frame.render_u16(kernel, tone, &mut b.u16s).unwrap();
                }
                let _ = frame.normalize_tone(kernel);
            });
            assert_eq!(
                n, 0,
                "{what} {hit:?} {kernel:?}: {n} allocator calls while rendering"
            );
            // The renders did real work: the image is not left at zero.
            assert!(b.f32s.iter().any(|&x| x > 0.0), "{what}: nothing rendered");
        }
    }
}

/// 256 spheres of varied materials on a 16 x 16 lattice in front of the
/// eye, half of them glossy, overlapping their neighbours.
fn many_spheres() -> Scene<256> {
    let mut scene = Scene::new(
        Camera::new(Vec3::new(0.0, 0.0, -40.0), 60.0, 96, 72),
        Vec3::new(1.0, -3.0, -2.0),
    );
    for k in 0..256 {
        let (x, y) = ((k % 16) as f32 - 7.5, (k / 16) as f32 - 7.5);
        let material = if k % 2 == 0 {
            Material::matte(1.0 + (k % 5) as f32)
        } else {
            Material::glossy(2.0, 0.5, (k % 40) as f32)
        };
        let center = Vec3::new(x * 2.0, y * 2.0, 10.0 + (k % 7) as f32);
        scene
            .push(Sphere::new(center, 1.3, material))
            .expect("valid sphere");
    }
    scene
}

#[test]
fn the_counter_sees_allocations() {
    // Guards the test itself: a counter that never counts proves nothing.
    let n = allocations_in(|| drop(std::hint::black_box(vec![1u8; 64])));
    assert!(n >= 2, "counted {n} calls for one allocation and one free");
}

#[test]
fn rendering_the_figures_does_not_allocate() {
    for n in FIGURES {
        let scene: Scene<1> = figure(n).expect("a figure");
        assert_renders_without_allocating(&scene, &format!("fig{n}"));
    }
}

#[test]
fn rendering_256_spheres_does_not_allocate() {
    assert_renders_without_allocating(&many_spheres(), "256 spheres");
}
