//! A small deterministic random source for the unit tests.

/// Uniform values in `[-0.5, 0.5)` from a xorshift64 generator started at `seed`
/// (non-zero).
pub fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}
