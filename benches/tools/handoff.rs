//! How long one cache line takes to go from one thread to another and
//! back: two threads pass a counter between them, each waiting for the
//! other's store. `cargo run --release -p spherecast-tests --example
//! handoff [ROUNDS]`.
//!
//! On the shared machines of this project the two vCPUs report one L3,
//! but the round trip says where they really sit: well under 100 ns for
//! two cores of one core complex, some 300 ns or more for cores on
//! different complexes, each with its own L3. On the second kind, a pass
//! that reads what the other thread wrote (a sort's next pass, a scatter
//! into lists the other thread's sort scratch held) waits on such
//! transfers. The placement of a guest's vCPUs can change from one
//! minute to the next: run it beside a two-thread measurement
//! (`benches/README.md`, "Preparing on two threads").

use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

fn main() -> ExitCode {
    let rounds = match std::env::args().nth(1).map(|s| s.parse::<u64>()) {
        None => 200_000,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("usage: handoff [ROUNDS]: ROUNDS a positive whole number");
            return ExitCode::from(2);
        }
    };
    let counter = Arc::new(AtomicU64::new(0));
    let other = Arc::clone(&counter);
    // The other thread answers each odd value with the next even one.
    let answer = std::thread::spawn(move || {
        for k in 0..rounds {
            while other.load(Ordering::Acquire) != 2 * k + 1 {
                std::hint::spin_loop();
            }
            other.store(2 * k + 2, Ordering::Release);
        }
    });
    let start = Instant::now();
    for k in 0..rounds {
        counter.store(2 * k + 1, Ordering::Release);
        while counter.load(Ordering::Acquire) != 2 * k + 2 {
            std::hint::spin_loop();
        }
    }
    let took = start.elapsed();
    if answer.join().is_err() {
        eprintln!("handoff: the answering thread panicked");
        return ExitCode::FAILURE;
    }
    let round_trip = took.as_secs_f64() * 1e9 / rounds as f64;
    println!("{rounds} round trips of one cache line between two threads: {round_trip:.0} ns each");
    ExitCode::SUCCESS
}
