//! Times the batched best-fit-rotation kernel: `cargo run --release -p cactus-arap
//! --example svd_bench` prints nanoseconds per 3x3 matrix.

use std::time::Instant;

use cactus_arap::svd3::{self, Block, LANES};

fn main() {
    let blocks = 1 << 14;
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let input: Vec<Block> = (0..blocks)
        .map(|_| {
            let mut b: Block = [[0.0; LANES]; 9];
            for row in b.iter_mut() {
                for x in row.iter_mut() {
                    *x = rnd();
                }
            }
            b
        })
        .collect();
    let mut out: Block = [[0.0; LANES]; 9];
    let mut best = f64::INFINITY;
    let mut check = 0.0;
    for _ in 0..5 {
        let t = Instant::now();
        for b in &input {
            svd3::rotations_block(b, &mut out);
            check += out[0][0];
        }
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!(
        "{:.1} ns per matrix (best of 5, {} matrices; checksum {check:.3})",
        best * 1e9 / (blocks * LANES) as f64,
        blocks * LANES
    );
}
