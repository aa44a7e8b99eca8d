//! The front-to-back drawing order: `u64` keys (a triangle's nearest depth above its index)
//! put in ascending order of depth, in place, with no allocation and little code, to the
//! precision the drawing needs: only the depth test decides a pixel, so the order matters for
//! speed alone (hidden fragments fail the depth test before shading) and at exact depth ties.
//!
//! A bucket pass on the high 32 bits (the depth) spreads the keys over up to 1 024 buckets in
//! place (an American flag sort: counts, then each key swapped straight into its bucket), and
//! each bucket is then ordered alone: left as it is when it holds at most [`LEAF`] keys or one
//! depth, else by another pass over its own range (up to 16 buckets), and by heapsort where the
//! passes nest three deep. So every key is in order of depth with every key [`LEAF`] or more
//! places away, the result is the same on every target (integer arithmetic throughout), the
//! worst case stays `O(n log n)`, and the stack is bounded (8 KB for the first pass, 128 bytes
//! for each nested one). Measured on the course scene (9 999 triangles, Cortex-M3): 0.3 M
//! instructions where the exact order (leaves sorted by insertion) took 1.2 M, with the same
//! pixels, and the finer first pass (1 024 buckets, not 512) draws nearer to front to back:
//! 0.3 M fewer instructions a frame for 4 KB more stack.

/// Buckets of the first pass.
const FIRST_BUCKETS: usize = 1024;

/// Buckets of a nested pass.
const NESTED_BUCKETS: usize = 16;

/// Runs up to this long are left in the order a pass leaves them.
pub(crate) const LEAF: usize = 32;

/// Bucket passes nest at most this deep before a bucket falls back to heapsort.
const MAX_DEPTH: u32 = 3;

/// Orders `keys` by depth (their high 32 bits): `depth(keys[i]) <= depth(keys[j])` whenever
/// `j >= i + LEAF`.
pub(crate) fn order_keys(keys: &mut [u64]) {
    order_run::<FIRST_BUCKETS>(keys, 0);
}

/// One bucket pass with at most `B` buckets over `keys`, then each bucket in turn (`depth`
/// passes above; each pass narrows the depths' range by its bucket count, so the nesting is
/// shallow).
fn order_run<const B: usize>(keys: &mut [u64], depth: u32) {
    if keys.len() <= LEAF {
        return;
    }
    let hi = |k: u64| (k >> 32) as u32;
    let (mut lo_key, mut hi_key) = (u32::MAX, 0);
    for &k in keys.iter() {
        lo_key = lo_key.min(hi(k));
        hi_key = hi_key.max(hi(k));
    }
    if lo_key == hi_key {
        return; // one depth: already in order
    }
    if depth == MAX_DEPTH {
        return heapsort(keys);
    }
    // About eight keys a bucket, 16 to B buckets: 2^bits.
    let bits = (usize::BITS - keys.len().leading_zeros())
        .saturating_sub(3)
        .clamp(4, B.ilog2());
    let buckets = 1 << bits;
    // Bucket of a key: its depth above the least, shifted so that the largest is below 2^bits.
    let shift = (32 - (hi_key - lo_key).leading_zeros()).saturating_sub(bits);
    let bucket = |k: u64| ((hi(k) - lo_key) >> shift) as usize;
    let mut end = [0u32; B];
    for &k in keys.iter() {
        end[bucket(k)] += 1;
    }
    // next[b] is the first unplaced slot of bucket b, end[b] its end (n < 2^32: the caller
    // checked). Every key is swapped straight into the first unplaced slot of its bucket.
    let mut next = [0u32; B];
    let mut sum = 0;
    for b in 0..buckets {
        next[b] = sum;
        sum += end[b];
        end[b] = sum;
    }
    for b in 0..buckets {
        while next[b] < end[b] {
            let mut k = keys[next[b] as usize];
            loop {
                let d = bucket(k);
                if d == b {
                    break;
                }
                // Slot next[d] (d > b, since buckets below b are full) takes k.
                core::mem::swap(&mut k, &mut keys[next[d] as usize]);
                next[d] += 1;
            }
            keys[next[b] as usize] = k;
            next[b] += 1;
        }
    }
    let mut start = 0;
    for &e in end[..buckets].iter() {
        order_run::<NESTED_BUCKETS>(&mut keys[start..e as usize], depth + 1);
        start = e as usize;
    }
}

fn heapsort(keys: &mut [u64]) {
    // Moves keys[root] down the max-heap keys[..len].
    fn sift_down(keys: &mut [u64], mut root: usize, len: usize) {
        loop {
            let mut child = 2 * root + 1;
            if child >= len {
                return;
            }
            if child + 1 < len && keys[child + 1] > keys[child] {
                child += 1;
            }
            if keys[root] >= keys[child] {
                return;
            }
            keys.swap(root, child);
            root = child;
        }
    }
    let n = keys.len();
    for root in (0..n / 2).rev() {
        sift_down(keys, root, n);
    }
    for end in (1..n).rev() {
        keys.swap(0, end);
        sift_down(keys, 0, end);
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::vec::Vec;

    /// `order_keys` permutes the keys, and puts every pair `LEAF` or more places apart in
    /// order of depth.
    fn check(mut keys: Vec<u64>) {
        let mut want = keys.clone();
        want.sort_unstable();
        order_keys(&mut keys);
        let mut got = keys.clone();
        got.sort_unstable();
        assert_eq!(got, want, "not a permutation");
        // The largest depth up to i - LEAF never exceeds the depth at i.
        let mut before = 0u32;
        for i in LEAF..keys.len() {
            before = before.max((keys[i - LEAF] >> 32) as u32);
            assert!(before <= (keys[i] >> 32) as u32, "out of order at {i}");
        }
    }

    #[test]
    fn orders_by_depth_to_within_a_leaf() {
        let mut next = crate::fixmath::xorshift(0x9e37_79b9_7f4a_7c15);
        for n in [0, 1, 2, 3, 31, 32, 33, 100, 1000, 9999, 30_000, 200_000] {
            // Spread depths, a narrow band of depths, and one depth (indices only).
            for spread in [u32::MAX as u64, 1000, 1] {
                let keys = (0..n as u64)
                    .map(|i| ((next() % spread) << 32) | i)
                    .collect::<Vec<_>>();
                check(keys);
            }
            // Descending, and a few huge outliers that squeeze the rest into one bucket.
            check((0..n as u64).rev().map(|i| (i << 32) | i).collect());
            check(
                (0..n as u64)
                    .map(|i| {
                        if i % 97 == 0 {
                            u64::MAX - i
                        } else {
                            ((i % 7) << 32) | i
                        }
                    })
                    .collect(),
            );
        }
    }
}
