//! The `spherecast` command-line tool.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::process::ExitCode;

use spherecast::{HostFrame, HostScene, image};
use spherecast_core::{FIGURES, HitMode, Kernel, Tone, figure};

fn main() -> ExitCode {
    match render_figures(Path::new("figures")) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("spherecast: {e}");
            ExitCode::from(2)
        }
    }
}

fn render_figures(dir: &Path) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(dir)?;
    for n in FIGURES {
        let scene: HostScene = figure(n).ok_or("no such figure")?;
        let frame = HostFrame::new(&scene, HitMode::Near)?;
        let mut pixels = vec![0u8; frame.pixel_count()];
        frame.render_u8(Kernel::Simd, Tone::Bound, &mut pixels)?;
        let path = dir.join(format!("fig{n}.png"));
        image::write_png_u8(
            BufWriter::new(File::create(&path)?),
            frame.width(),
            frame.height(),
            &pixels,
        )?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
