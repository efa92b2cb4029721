//! Sorting the builders' records by key (their first word), ties in the
//! order given: a radix sort (passes of a byte, least significant first,
//! each stable) through scratch words the caller has free. The records
//! carry what the scatter after the sort needs, so that it reads them in
//! turn instead of looking each sphere up at random (which, for a million
//! spheres, cost more than the sort).

//!
//! With a [`Fork`] of more than one thread, the halves are sorted at once
//! and merged, the merge itself split where the halves' ranks meet. The
//! result does not depend on how the work was split: key and index
//! together are unique.

use crate::fork::{self, Fork};

/// Records below which a sort is not split between threads (small in the
/// tests, so that they split and merge several times).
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
    split_sort(fork, fork.width(), records, scratch);
}

/// The order of records: key, then index.
fn key<const W: usize>(r: &[u32; W]) -> u64 {
    u64::from(r[0]) << 32 | u64::from(r[1])
}

/// Sorts `records` with `ways` threads of `fork`, through `scratch` (as
/// long).
fn split_sort<F: Fork, const W: usize>(
    fork: &F,
    ways: usize,
    records: &mut [[u32; W]],
    scratch: &mut [[u32; W]],
) {
    let n = records.len();
    if ways < 2 || n < 2 * SPLIT_AT {
        radix(records, scratch);
        return;
    }
    let mid = n / 2;
    {
        let (ra, rb) = records.split_at_mut(mid);
        let (sa, sb) = scratch.split_at_mut(mid);
        fork.join(
            || split_sort(fork, ways / 2, ra, sa),
            || split_sort(fork, ways - ways / 2, rb, sb),
        );
        merge(fork, ways, ra, rb, scratch);
    }
    fork::for_each(fork, (records, &scratch[..]), &|_, (to, from)| {
        to.copy_from_slice(from);
    });
}

/// Merges the sorted `a` and `b` into `out`, with `ways` threads.
fn merge<F: Fork, const W: usize>(
    fork: &F,
    ways: usize,
    a: &[[u32; W]],
    b: &[[u32; W]],
    out: &mut [[u32; W]],
) {
    let n = out.len();
    if ways < 2 || n < 2 * SPLIT_AT {
        let (mut i, mut j) = (0, 0);
        for slot in out.iter_mut() {
            let take_a = j == b.len() || (i < a.len() && key(&a[i]) < key(&b[j]));
            if take_a {
                *slot = a[i];
                i += 1;
            } else {
                *slot = b[j];
                j += 1;
            }
        }
        return;
    }
    // The first half of the output is a[..i] and b[..half - i], for the
    // one i at which a[i] no longer sorts before b[half - i - 1].
    let half = n / 2;
    let (mut lo, mut hi) = (half.saturating_sub(b.len()), half.min(a.len()));
    while lo < hi {
        let i = lo + (hi - lo) / 2;
        if key(&a[i]) < key(&b[half - i - 1]) {
            lo = i + 1;
        } else {
            hi = i;
        }
    }
    let (i, j) = (lo, half - lo);
    let (oa, ob) = out.split_at_mut(half);
    fork.join(
        || merge(fork, ways / 2, &a[..i], &b[..j], oa),
        || merge(fork, ways - ways / 2, &a[i..], &b[j..], ob),
    );
}

/// The radix sort of `records`, through `scratch` (as long).
fn radix<const W: usize>(records: &mut [[u32; W]], scratch: &mut [[u32; W]]) {
    let mut counts = [[0u32; 256]; 4];
    for r in records.iter() {
        for (d, count) in counts.iter_mut().enumerate() {
            count[(r[0] >> (8 * d) & 0xff) as usize] += 1;
        }
    }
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
            let b = (r[0] >> (8 * d) & 0xff) as usize;
            to[count[b] as usize] = *r;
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
}
