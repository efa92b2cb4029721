//! Sorting the builders' records by key (their first word), ties in the
//! order given: a radix sort (passes of a byte, least significant first,
//! each stable) through scratch words the caller has free. The records
//! carry what the scatter after the sort needs, so that it reads them in
//! turn instead of looking each sphere up at random (which, for a million
//! spheres, cost more than the sort).

//!
//! With a [`Fork`] of more than one thread, each pass is split in two
//! halves of the records: each half counts its bytes, and each scatters
//! into its own share of every byte's run in the output (the first
//! half's records of a byte go before the second half's, as one pass
//! would place them). The result does not depend on how the work was
//! split: the sort is stable and key and index together are unique.

use crate::fork::{self, Fork};
use crate::prefetch::prefetch;

/// How far ahead of each write a pass names the cache line of its run,
/// in words: four lines. (Two and four lines did equally well on the 2^17
/// cloud's sorts; the prefetch is what matters, `crate::prefetch`.)
const AHEAD: usize = 64;

/// Records below which a sort is not split between threads (small in the
/// tests, so that they split several times).
const SPLIT_AT: usize = if cfg!(test) { 512 } else { 16 * 1024 };

/// Sorts `records` (given in index order, the index their second word)
/// by key, then index, on `fork`'s threads, using `scratch` when it holds
/// as many records.
pub(crate) fn sort_records_in<F: Fork, const W: usize>(
    fork: &F,
    records: &mut [[u32; W]],
    scratch: &mut [u32],
) {
    let (scratch, _) = scratch.as_chunks_mut::<W>();
    if scratch.len() < records.len() {
        records.sort_unstable_by_key(key);
        return;
    }
    let scratch = &mut scratch[..records.len()];
    split_sort(fork, records, scratch);
}

/// The order of records: key, then index.
fn key<const W: usize>(r: &[u32; W]) -> u64 {
    u64::from(r[0]) << 32 | u64::from(r[1])
}

/// Sorts `records` on `fork`'s threads (two halves at most), through
/// `scratch` (as long).
fn split_sort<F: Fork, const W: usize>(
    fork: &F,
    records: &mut [[u32; W]],
    scratch: &mut [[u32; W]],
) {
    let n = records.len();
    if fork.width() < 2 || n < 2 * SPLIT_AT {
        radix(records, scratch);
        return;
    }
    let (all_a, all_b) = {
        let (a, b) = records.split_at(n / 2);
        fork.join(|| byte_counts(a), || byte_counts(b))
    };
    let (mut in_scratch, mut moved) = (false, false);
    for d in 0..4 {
        // A byte that all keys share needs no pass.
        if (0..256).any(|v| (all_a[d][v] + all_b[d][v]) as usize == n) {
            continue;
        }
        let (from, to): (&[[u32; W]], &mut [[u32; W]]) = if in_scratch {
            (scratch, records)
        } else {
            (records, scratch)
        };
        let (from_a, from_b) = from.split_at(n / 2);
        // The halves of the first pass are the ones counted; later passes
        // count the halves the last one left.
        let (ca, cb) = if moved {
            let one = |half: &[[u32; W]]| {
                let mut count = [0u32; 256];
                for r in half {
                    count[digit(r, d)] += 1;
                }
                count
            };
            fork.join(|| one(from_a), || one(from_b))
        } else {
            (all_a[d], all_b[d])
        };
        // Each byte's run in `to`: the first half's records, then the
        // second's.
        let mut runs_a: [&mut [[u32; W]]; 256] = core::array::from_fn(|_| Default::default());
        let mut runs_b: [&mut [[u32; W]]; 256] = core::array::from_fn(|_| Default::default());
        let mut rest = to;
        for v in 0..256 {
            let (a, r) = core::mem::take(&mut rest).split_at_mut(ca[v] as usize);
            let (b, r) = r.split_at_mut(cb[v] as usize);
            (runs_a[v], runs_b[v], rest) = (a, b, r);
        }
        let scatter = |half: &[[u32; W]], runs: [&mut [[u32; W]]; 256]| {
            let mut at = [0usize; 256];
            for r in half {
                let v = digit(r, d);
                prefetch(runs[v].as_ptr().wrapping_add(at[v] + AHEAD / W));
                runs[v][at[v]] = *r;
                at[v] += 1;
            }
        };
        fork.join(|| scatter(from_a, runs_a), || scatter(from_b, runs_b));
        (in_scratch, moved) = (!in_scratch, true);
    }
    if in_scratch {
        fork::for_each(fork, (records, &scratch[..]), &|_, (to, from)| {
            to.copy_from_slice(from);
        });
    }
}

/// Byte `d` of a record's key.
#[inline]
fn digit<const W: usize>(r: &[u32; W], d: usize) -> usize {
    (r[0] >> (8 * d) & 0xff) as usize
}

/// How many of `records` have each value of each byte of their key.
fn byte_counts<const W: usize>(records: &[[u32; W]]) -> [[u32; 256]; 4] {
    let mut counts = [[0u32; 256]; 4];
    for r in records {
        for (d, count) in counts.iter_mut().enumerate() {
            count[digit(r, d)] += 1;
        }
    }
    counts
}

/// The radix sort of `records`, through `scratch` (as long).
fn radix<const W: usize>(records: &mut [[u32; W]], scratch: &mut [[u32; W]]) {
    let mut counts = byte_counts(records);
    // Each pass moves the records between the two buffers; a byte that
    // all keys share needs no pass.
    let mut in_scratch = false;
    for (d, count) in counts.iter_mut().enumerate() {
        if count.iter().any(|&c| c as usize == records.len()) {
            continue;
        }
        let mut start = 0;
        for c in count.iter_mut() {
            (*c, start) = (start, start + *c);
        }
        let (from, to): (&[[u32; W]], &mut [[u32; W]]) = if in_scratch {
            (scratch, records)
        } else {
            (records, scratch)
        };
        for r in from {
            let b = digit(r, d);
            let at = count[b] as usize;
            prefetch(to.as_ptr().wrapping_add(at + AHEAD / W));
            to[at] = *r;
            count[b] += 1;
        }
        in_scratch = !in_scratch;
    }
    if in_scratch {
        records.copy_from_slice(scratch);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Records with keys from a small range (many ties) or the whole
    /// range, in index order, as the builders make them.
    fn records(n: usize, spread: u32) -> [[u32; 4]; 10_000] {
        assert!(n <= 10_000);
        let mut x = 0x2545_f491u32;
        core::array::from_fn(|i| {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            [x % spread, i as u32, x, !x]
        })
    }

    #[test]
    fn split_sorts_equal_one_sort_by_key_then_index() {
        for (n, spread) in [
            (10_000, 300),
            (10_000, u32::MAX),
            (4_001, 7),
            (3_000, 1),
            (1_025, 2),
        ] {
            let given = records(n, spread);
            let mut expected = given;
            expected[..n].sort_by_key(key);
            for ways in [1, 2, 3, 4] {
                let mut got = given;
                let mut scratch = [0u32; 4 * 10_000];
                sort_records_in(&fork::Backwards(ways), &mut got[..n], &mut scratch);
                assert!(
                    got[..n] == expected[..n],
                    "n {n}, keys < {spread}, {ways} ways"
                );
            }
        }
    }

    #[test]
    fn split_sorts_of_two_word_records_skip_the_bytes_all_keys_share() {
        // Keys whose lowest byte is always the same (as the tiles' depth
        // keys) or whose two middle bytes are: the first pass that runs
        // is not the first byte's, or a pass between two is skipped.
        for shape in [
            |x: u32| x << 8 | 0xff,
            |x: u32| (x & 0xff) | (x >> 8 & 0xff) << 24,
        ] {
            let given: [[u32; 2]; 6_000] = core::array::from_fn(|i| {
                let x = (i as u32).wrapping_mul(0x9e37_79b9) >> 13;
                [shape(x), i as u32]
            });
            let mut expected = given;
            expected.sort_by_key(key);
            for ways in [1, 2] {
                let mut got = given;
                let mut scratch = [0u32; 2 * 6_000];
                sort_records_in(&fork::Backwards(ways), &mut got, &mut scratch);
                assert!(got == expected, "{ways} ways");
            }
        }
    }
}
