//! Benchmark (not a test): what an undo or redo of a shape costs at n vertices, copy by
//! copy, on the path the editor takes: the document takes the stored shape (one n × 3
//! f64 copy) and refreshes its f32 copy for the GPU and picking, the session hands the
//! solver a `Command::Pose` (one more copy), and for a Web Worker the wire encodes it and
//! the worker decodes it.
//!
//!   cargo run --release -p cactus-live --example pose_bench [N]      (default 1 000 000)

use std::time::Instant;

use cactus_arap::RigidTransform;
use cactus_live::Command;
use cactus_live::wire::Wire;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1_000_000);
    let stored: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            let t = i as f64 * 1e-3;
            [t.sin(), t.cos(), t * 1e-3]
        })
        .collect();
    let mut cur_pos = vec![[0.0; 3]; n];
    let mut cur_f32: Vec<[f32; 3]> = Vec::with_capacity(n);
    let rounds = 10;
    let mut ms = [0.0f64; 5];
    for _ in 0..rounds {
        let t = Instant::now();
        cur_pos.clone_from(&stored);
        ms[0] += t.elapsed().as_secs_f64() * 1e3;

        let t = Instant::now();
        cur_f32.clear();
        cur_f32.extend(cur_pos.iter().map(|p| p.map(|c| c as f32)));
        ms[1] += t.elapsed().as_secs_f64() * 1e3;

        let t = Instant::now();
        let command = Command::Pose {
            epoch: 1,
            positions: stored.to_vec(),
            transforms: vec![RigidTransform::IDENTITY],
        };
        ms[2] += t.elapsed().as_secs_f64() * 1e3;

        let t = Instant::now();
        let wire = Wire::from_command(&command);
        ms[3] += t.elapsed().as_secs_f64() * 1e3;

        let t = Instant::now();
        let back = wire.to_command().expect("decodes");
        ms[4] += t.elapsed().as_secs_f64() * 1e3;
        assert_eq!(back, command);
        std::hint::black_box((&cur_pos, &cur_f32));
    }
    let avg = ms.map(|m| m / rounds as f64);
    println!(
        "n {n}: document copy {:.1} ms, f32 copy {:.1} ms, pose command {:.1} ms (inline or \
         thread engine: {:.1} ms in all); wire encode {:.1} ms, decode {:.1} ms (web worker: \
         {:.1} ms in all, plus postMessage)",
        avg[0],
        avg[1],
        avg[2],
        avg[0] + avg[1] + avg[2],
        avg[3],
        avg[4],
        avg.iter().sum::<f64>()
    );
}
