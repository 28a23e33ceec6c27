// Shared by the targets whose seeds come from the real encoders (included with
// `include!`): with CACTUS_FUZZ_WRITE_SEEDS=DIR set, the target's init writes its seeds
// into DIR and exits instead of fuzzing. `make_seeds.py` runs it so.

/// Writes `seeds` (file name, bytes) into $CACTUS_FUZZ_WRITE_SEEDS and exits, when set.
#[allow(dead_code)]
fn write_seeds_if_asked(seeds: impl FnOnce() -> Vec<(String, Vec<u8>)>) {
    let Some(dir) = std::env::var_os("CACTUS_FUZZ_WRITE_SEEDS") else {
        return;
    };
    let dir = std::path::PathBuf::from(dir);
    std::fs::create_dir_all(&dir).expect("seed directory");
    let seeds = seeds();
    for (name, bytes) in &seeds {
        std::fs::write(dir.join(name), bytes).expect("write a seed");
    }
    eprintln!("{} seeds written to {}", seeds.len(), dir.display());
    std::process::exit(0);
}
