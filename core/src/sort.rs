//! Sorting the front-to-back drawing order: `u64` keys (a triangle's nearest depth above its
//! index) in ascending order, in place, with no allocation and little code.
//!
//! A bucket pass on the high 32 bits (the depth) spreads the keys over up to 256 buckets in
//! place (an American flag sort: counts, then each key swapped straight into its bucket), and
//! each bucket is then sorted alone: by insertion when it is small, else by another pass over
//! its own range, and by heapsort where its depths are all equal or the passes nest three deep.
//! So the worst case stays `O(n log n)` whatever the keys, and the stack is bounded (2 KB a
//! pass, three passes deep). The result is the sorted slice, as `sort_unstable` gives it, from
//! much less code (the standard sort was about 8 KB of Cortex-M3 firmware).

/// The most buckets of one in-place pass.
const BUCKETS: usize = 256;

/// Buckets up to this long are sorted by insertion (quadratic, but cheap on short runs).
const INSERTION_MAX: usize = 48;

/// Bucket passes nest at most this deep before a bucket falls back to heapsort.
const MAX_DEPTH: u32 = 3;

/// Sorts `keys` ascending.
pub(crate) fn sort_keys(keys: &mut [u64]) {
    sort_run(keys, 0);
}

/// Sorts `keys` by insertion when short, by heapsort when their depths are all equal or the
/// passes nest too deep, else by one bucket pass and each bucket in turn (`depth` passes
/// above; each pass narrows the depths' range by its bucket count, so the nesting is shallow).
fn sort_run(keys: &mut [u64], depth: u32) {
    if keys.len() <= INSERTION_MAX {
        return insertion_sort(keys);
    }
    let hi = |k: u64| (k >> 32) as u32;
    let (mut lo_key, mut hi_key) = (u32::MAX, 0);
    for &k in keys.iter() {
        lo_key = lo_key.min(hi(k));
        hi_key = hi_key.max(hi(k));
    }
    if lo_key == hi_key || depth == MAX_DEPTH {
        return heapsort(keys);
    }
    // About four keys a bucket, 16 to 256 buckets: 2^bits.
    let bits = (usize::BITS - keys.len().leading_zeros()).clamp(6, 10) - 2;
    let buckets = 1 << bits;
    // Bucket of a key: its depth above the least, shifted so that the largest is below 2^bits.
    let shift = (32 - (hi_key - lo_key).leading_zeros()).saturating_sub(bits);
    let bucket = |k: u64| ((hi(k) - lo_key) >> shift) as usize;
    let mut end = [0u32; BUCKETS];
    for &k in keys.iter() {
        end[bucket(k)] += 1;
    }
    // next[b] is the first unplaced slot of bucket b, end[b] its end (n < 2^32: the caller
    // checked). Every key is swapped straight into the first unplaced slot of its bucket.
    let mut next = [0u32; BUCKETS];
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
        sort_run(&mut keys[start..e as usize], depth + 1);
        start = e as usize;
    }
}

fn insertion_sort(keys: &mut [u64]) {
    for i in 1..keys.len() {
        let k = keys[i];
        let mut j = i;
        while j > 0 && keys[j - 1] > k {
            keys[j] = keys[j - 1];
            j -= 1;
        }
        keys[j] = k;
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

    fn check(mut keys: Vec<u64>) {
        let mut want = keys.clone();
        want.sort_unstable();
        sort_keys(&mut keys);
        assert_eq!(keys, want);
    }

    #[test]
    fn sorts_like_the_standard_sort() {
        let mut next = crate::fixmath::xorshift(0x9e37_79b9_7f4a_7c15);
        for n in [0, 1, 2, 3, 47, 48, 49, 100, 1000, 9999, 30_000] {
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
