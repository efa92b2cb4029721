//! Filling the lists of a grid of cells (the screen tiles, the light
//! grid) from records sorted in list order: count each cell's entries
//! (in any order: the builders count before they sort, and the count
//! tells them whether the lists fit), turn the counts into starts,
//! scatter.
//!
//! With a [`Fork`] of two or more threads, the records are counted in two
//! halves at once, each into its own table when there are words to spare
//! for a second one, and the grid is cut into two bands of rows, each
//! band's entries scattered by its own thread from all the records (a
//! band writes only its own cells, so the lists are the same as one pass
//! makes). Scattering the two halves of the records at once instead had
//! both threads writing into the same cache lines (a cell's list is the
//! first half's entries, then the second's), which cost more than the
//! second thread gained.

use core::ops::Range;

use crate::fork::Fork;

/// Records below which the fill is not split between threads.
const SPLIT_AT: usize = 16 * 1024;

/// How records enter a grid's cells.
pub(crate) trait Enter: Sync {
    /// Calls `emit(cells, entry)` for each run of consecutive cells (a
    /// half-open range, part of one row) of rows `rows.0 .. rows.1` that
    /// record `rec` enters with the same entry, in the order of the cells.
    /// (Runs, not cells: the count then writes two words a run and the
    /// fill walks a slice of cursors, where a call a cell spent a third
    /// of the fill's time on the loop around the call.)
    fn enter(&self, rec: &[u32; 4], rows: (u32, u32), emit: impl FnMut(Range<usize>, u32));
}

/// Counts into `table` (`cols * rows + 1` words) the entries `records`
/// make in each cell, and returns how many they make in all; `spare` is
/// scratch (a second table of counts, when it holds one). [`scatter`]
/// then fills the lists.
pub(crate) fn count<F: Fork, E: Enter>(
    fork: &F,
    grid: &E,
    records: &[[u32; 4]],
    (cols, rows): (u32, u32),
    table: &mut [u32],
    spare: &mut [u32],
) -> usize {
    let cells = table.len() - 1;
    debug_assert_eq!(cells, (cols * rows) as usize);
    let all = (0, rows);
    table.fill(0);
    if splits(fork, records, rows) && spare.len() >= cells {
        let (front, back) = records.split_at(records.len() / 2);
        let second = &mut spare[..cells];
        second.fill(0);
        let first = &mut table[..cells];
        fork.join(
            || count_rows(grid, front, all, first, 0),
            || count_rows(grid, back, all, second, 0),
        );
        for (a, b) in first.iter_mut().zip(second.iter()) {
            *a += *b;
        }
    } else if splits(fork, records, rows) {
        let mid = rows / 2;
        let (a, b) = table[..cells].split_at_mut((mid * cols) as usize);
        fork.join(
            || count_rows(grid, records, (0, mid), a, 0),
            || count_rows(grid, records, (mid, rows), b, (mid * cols) as usize),
        );
    } else {
        count_rows(grid, records, all, &mut table[..cells], 0);
    }
    table.iter().map(|&c| c as usize).sum()
}

/// Fills `entries` from `records`, in their order, with `table` as
/// [`count`] left it: afterwards cell `t`'s list is
/// `entries[table[t] .. table[t + 1]]`. `entries` must hold exactly the
/// entries the records make.
pub(crate) fn scatter<F: Fork, E: Enter>(
    fork: &F,
    grid: &E,
    records: &[[u32; 4]],
    (cols, rows): (u32, u32),
    table: &mut [u32],
    entries: &mut [u32],
) {
    let cells = table.len() - 1;
    let mut start = 0;
    for t in table.iter_mut() {
        (*t, start) = (start, start + *t);
    }
    assert_eq!(table[cells] as usize, entries.len(), "the entries counted");
    if splits(fork, records, rows) {
        let mid = rows / 2;
        let (a, b) = table[..cells].split_at_mut((mid * cols) as usize);
        let (ea, eb) = entries.split_at_mut(b[0] as usize);
        let base = ea.len();
        fork.join(
            || scatter_rows(grid, records, (0, mid), a, ea, 0, 0),
            || {
                scatter_rows(
                    grid,
                    records,
                    (mid, rows),
                    b,
                    eb,
                    (mid * cols) as usize,
                    base,
                )
            },
        );
    } else {
        scatter_rows(grid, records, (0, rows), &mut table[..cells], entries, 0, 0);
    }
    // Each cell's cursor ended at its end, which is the next one's start.
    table.copy_within(..cells, 1);
    table[0] = 0;
}

/// Whether a fill is split between two threads.
fn splits<F: Fork>(fork: &F, records: &[[u32; 4]], rows: u32) -> bool {
    fork.width() >= 2 && records.len() >= SPLIT_AT && rows >= 2
}

/// Counts the entries of `records` in rows `rows` into `counts`, the
/// counts of the cells from `first` on (all zero at first).
fn count_rows<E: Enter>(
    grid: &E,
    records: &[[u32; 4]],
    rows: (u32, u32),
    counts: &mut [u32],
    first: usize,
) {
    // Two writes a run, not one a cell: each run adds one where it starts
    // and takes one where it ends, and a running sum then gives each
    // cell's count. A run ends within its row, so at most at the end of
    // `counts`, where nothing need be taken. The partial sums wrap below
    // zero on the way; the counts they end at do not.
    for rec in records {
        grid.enter(rec, rows, |cells, _| {
            let start = &mut counts[cells.start - first];
            *start = start.wrapping_add(1);
            if let Some(end) = counts.get_mut(cells.end - first) {
                *end = end.wrapping_sub(1);
            }
        });
    }
    let mut sum = 0u32;
    for c in counts {
        sum = sum.wrapping_add(*c);
        *c = sum;
    }
}

/// Writes the entries of `records` in rows `rows` at the cursors of
/// `cursors` (the cells from `first` on) into `entries`, which start at
/// entry `base`.
fn scatter_rows<E: Enter>(
    grid: &E,
    records: &[[u32; 4]],
    rows: (u32, u32),
    cursors: &mut [u32],
    entries: &mut [u32],
    first: usize,
    base: usize,
) {
    for rec in records {
        grid.enter(rec, rows, |cells, entry| {
            for at in &mut cursors[cells.start - first..cells.end - first] {
                entries[*at as usize - base] = entry;
                *at += 1;
            }
        });
    }
}
