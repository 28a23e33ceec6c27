//! Fixed work chunks of the per-vertex passes. With the `parallel` feature the chunks run
//! on rayon's pool; every chunk writes its own slice and its own partial sums, and the
//! partials are summed in chunk order, so the results are bitwise the same for any
//! thread count.

/// Vertices (or triangles) per work chunk.
pub const CHUNK: usize = 2048;

/// Number of chunks for `len` items.
pub fn chunk_count(len: usize) -> usize {
    len.div_ceil(CHUNK)
}

/// Runs `f(chunk_index, out_chunk, side_chunk) -> partial` over fixed chunks of `out`
/// and, alongside, chunks of `per` entries of `side`, on rayon's pool, storing the
/// partials in `partials` (length `chunk_count(out.len())`).
#[cfg(feature = "parallel")]
pub fn for_chunks_with<T: Send, U: Send, P: Send, F>(
    out: &mut [T],
    side: &mut [U],
    per: usize,
    partials: &mut [P],
    f: F,
) where
    F: Fn(usize, &mut [T], &mut [U]) -> P + Sync + Send,
{
    use rayon::prelude::*;
    out.par_chunks_mut(CHUNK)
        .zip(side.par_chunks_mut(per))
        .zip(partials.par_iter_mut())
        .enumerate()
        .for_each(|(c, ((chunk, s), p))| *p = f(c, chunk, s));
}

/// Runs `f(chunk_index, out_chunk) -> partial` over fixed chunks of `out` (parallel with
/// the `parallel` feature) and returns the partials summed in chunk order.
pub fn for_chunks_sum<T: Send, F>(out: &mut [T], f: F) -> f64
where
    F: Fn(usize, &mut [T]) -> f64 + Sync + Send,
{
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        let partials: Vec<f64> = out
            .par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(c, chunk)| f(c, chunk))
            .collect();
        partials.iter().sum()
    }
    #[cfg(not(feature = "parallel"))]
    {
        let mut sum = 0.0;
        for (c, chunk) in out.chunks_mut(CHUNK).enumerate() {
            sum += f(c, chunk);
        }
        sum
    }
}
