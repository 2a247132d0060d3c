//! Seeded random streams.

use rand::SeedableRng;

/// The named, portable generator used for every random choice in a decision.
pub type DecisionRng = rand_xoshiro::Xoshiro256PlusPlus;

/// SplitMix64 finaliser: a bijective mix of a 64-bit word.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Derive the seed of an independent stream `stream` from a parent `seed`.
///
/// Used so that each run, decision and mechanism evaluation owns its random stream: results do
/// not depend on evaluation order or thread count.
#[inline]
pub fn derive_seed(seed: u64, stream: u64) -> u64 {
    mix64(mix64(seed) ^ mix64(stream.wrapping_add(0x632B_E59B_D9B4_E019)))
}

/// A [`DecisionRng`] for stream `stream` of `seed`.
pub fn stream_rng(seed: u64, stream: u64) -> DecisionRng {
    DecisionRng::seed_from_u64(derive_seed(seed, stream))
}

/// Hash a name (e.g. a mechanism name) into a stream index, stable across platforms and runs.
pub fn name_stream(name: &str) -> u64 {
    // FNV-1a, then mixed.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in name.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x100_0000_01b3);
    }
    mix64(h)
}

/// How many 64-bit words [`sample_distinct_indices`] keeps its drawn indices in (up to 1024
/// contexts, such as the 360 beams of a lidar); more contexts are searched for in `out`.
const SEEN_WORDS: usize = 16;

/// Fill `out` (cleared first) with `count.min(n)` distinct indices in `0..n`, drawn uniformly
/// without replacement in draw order: how perception models sub-sample their contexts (beams).
pub fn sample_distinct_indices(count: usize, n: usize, rng: &mut DecisionRng, out: &mut Vec<u16>) {
    use rand::RngExt;
    out.clear();
    let count = count.min(n);
    if n <= 64 * SEEN_WORDS {
        // The indices drawn so far as bits: the same draws and order as the search below.
        let mut seen = [0u64; SEEN_WORDS];
        while out.len() < count {
            let b = rng.random_range(0..n);
            let (word, bit) = (b / 64, 1u64 << (b % 64));
            if seen[word] & bit == 0 {
                seen[word] |= bit;
                out.push(b as u16);
            }
        }
        return;
    }
    while out.len() < count {
        let b = rng.random_range(0..n) as u16;
        if !out.contains(&b) {
            out.push(b);
        }
    }
}
