//! `cargo run --release --example cloud -- N DIR [SEED]`: writes the cloud
//! of N spheres (see `benches/cloud.rs`) as DIR/cloudN.toml + .csv and the
//! Embree peer's DIR/cloudN.txt.

use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n = args.first().and_then(|n| n.parse::<usize>().ok());
    let (Some(n), Some(dir)) = (n.filter(|&n| n > 0), args.get(1)) else {
        eprintln!("usage: cloud N DIR [SEED]");
        return ExitCode::from(2);
    };
    let seed = args
        .get(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(spherecast_tests::cloud::SEED);
    match spherecast_tests::cloud::write(n, seed, Path::new(dir)) {
        Ok(path) => {
            println!("{}", path.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("cloud: {e}");
            ExitCode::FAILURE
        }
    }
}
