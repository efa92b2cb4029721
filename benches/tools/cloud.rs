//! Writes a cloud scene (see `tests/host_support/cloud.rs`) as a scene file
//! with a CSV sphere table: `cargo run --release -p spherecast-tests --example cloud -- N DIR
//! [SEED] [--inside | --far]`, then `spherecast bench DIR/cloudN.toml --threads 1`
//! (`--inside`: `cloudN-inside.toml`, the eye at the cloud's centre;
//! `--far`: `cloudN-far.toml`, the eye ten times as far).

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let inside = args.iter().any(|a| a == "--inside");
    let far = args.iter().any(|a| a == "--far");
    args.retain(|a| a != "--inside" && a != "--far");
    let (Some(n), Some(dir), false) = (
        args.first().and_then(|n| n.parse::<usize>().ok()),
        args.get(1),
        inside && far,
    ) else {
        eprintln!(
            "usage: cloud N DIR [SEED] [--inside | --far]: N spheres (1 ..= 4194304), files into DIR"
        );
        return ExitCode::from(2);
    };
    let seed = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    if !(1..=spherecast::MAX_SPHERES).contains(&n) {
        eprintln!(
            "cloud: N = {n} is outside 1 ..= {}",
            spherecast::MAX_SPHERES
        );
        return ExitCode::from(2);
    }
    let mut scene = spherecast_tests::cloud::cloud(n, seed);
    if inside {
        scene = spherecast_tests::cloud::inside(scene);
    }
    if far {
        scene = spherecast_tests::cloud::far(scene);
    }
    match spherecast_tests::cloud::write(&scene, &PathBuf::from(dir)) {
        Ok(path) => {
            println!("wrote {}", path.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("cloud: cannot write into {dir}: {e}");
            ExitCode::FAILURE
        }
    }
}
