//! The bins' sorting and selection, written out small: `core`'s
//! `sort_unstable` and `select_nth_unstable` are about 6 KB of code, a
//! fifth of a minimal firmware's flash, for lists of at most a few hundred
//! entries built once per frame.

/// Sorts `v` by `less`, a strict weak order (Shell's sort, Ciura's gaps:
/// in place, no recursion, O(n^1.3) in practice).
pub(crate) fn sort_by<T: Copy>(v: &mut [T], less: impl Fn(&T, &T) -> bool) {
    const GAPS: [usize; 8] = [701, 301, 132, 57, 23, 10, 4, 1];
    for gap in GAPS {
        for i in gap..v.len() {
            let x = v[i];
            let mut j = i;
            while j >= gap && less(&x, &v[j - gap]) {
                v[j] = v[j - gap];
                j -= gap;
            }
            v[j] = x;
        }
    }
}

/// The `M`-th largest of `items` by `less` (`M >= 1`; the smallest item
/// when there are fewer than `M`), kept among the `M` largest so far.
pub(crate) fn nth_largest<T: Copy, const M: usize>(
    items: impl IntoIterator<Item = T>,
    less: impl Fn(&T, &T) -> bool,
) -> Option<T> {
    let mut top: heapless::Vec<T, M> = heapless::Vec::new();
    for x in items {
        // `top` is sorted largest first.
        if top.len() == M {
            if !less(&top[M - 1], &x) {
                continue;
            }
            top.pop();
        }
        let at = top.iter().position(|t| less(t, &x)).unwrap_or(top.len());
        // Cannot fail: one was popped, or there was room.
        let _ = top.insert(at, x);
    }
    top.last().copied()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A seeded run of numbers with repeats.
    fn numbers(n: usize, seed: u32) -> heapless::Vec<u32, 2048> {
        let mut s = seed | 1;
        (0..n)
            .map(|_| {
                s ^= s << 13;
                s ^= s >> 17;
                s ^= s << 5;
                s % 97
            })
            .collect()
    }

    #[test]
    fn sorts_like_the_standard_sort() {
        for (n, seed) in [(0, 1), (1, 2), (7, 3), (100, 4), (1500, 5)] {
            let mut ours = numbers(n, seed);
            let mut std = ours.clone();
            sort_by(&mut ours, |a, b| a < b);
            std.sort_unstable();
            assert_eq!(ours, std, "n = {n}");
        }
    }

    #[test]
    fn selects_like_the_standard_selection() {
        for (n, seed) in [(1, 2), (9, 3), (10, 6), (300, 4), (1500, 5)] {
            let mut v = numbers(n, seed);
            let got = nth_largest::<_, 9>(v.iter().copied(), |a, b| a < b);
            let expected = if n >= 9 {
                let k = n - 9;
                *v.select_nth_unstable(k).1
            } else {
                *v.iter().min().unwrap()
            };
            assert_eq!(got, Some(expected), "n = {n}");
        }
        assert_eq!(nth_largest::<u32, 3>([], |a, b| a < b), None);
    }
}
