//! Sorting the builders' records by key (their first word), ties in the
//! order given: a radix sort (passes of a byte, least significant first,
//! each stable) through scratch words the caller has free. The records
//! carry what the scatter after the sort needs, so that it reads them in
//! turn instead of looking each sphere up at random (which, for a million
//! spheres, cost more than the sort).

/// Sorts `records` (given in index order, the index their second word)
/// by key, then index, using `scratch` when it holds as many records.
pub(crate) fn sort_records<const W: usize>(records: &mut [[u32; W]], scratch: &mut [u32]) {
    let (scratch, _) = scratch.as_chunks_mut::<W>();
    if scratch.len() < records.len() {
        records.sort_unstable_by_key(|r| u64::from(r[0]) << 32 | u64::from(r[1]));
        return;
    }
    let scratch = &mut scratch[..records.len()];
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
