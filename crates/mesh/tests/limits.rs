//! The loader's limits against decompression bombs of every format: a few MB of gzip
//! that expand to 2 GiB. Each must end with a clear error within a second of CPU time
//! and with bounded memory,
//! both under the default limits (the expansion-ratio check stops them) and with that
//! check off and smaller count and size limits (the limits checked while streaming
//! stop them). Each bomb is loaded in a child process (this test binary, running the
//! ignored test `bomb_child`) so that its peak memory can be read from
//! `/proc/self/status`.
//!
//! The bombs are built in memory without compressing gigabytes: the repeated chunk is
//! deflated once, ending in a full flush so that its blocks refer to nothing before
//! them, and its bytes are repeated; the trailer's CRC comes from combining CRCs.

use std::time::Instant;

use cactus_mesh::{Limits, MeshError, load_bytes_with};
use flate2::{Compress, Compression, Crc, FlushCompress};

/// Decompressed size of every bomb.
const BOMB_BYTES: usize = 2 << 30;
/// Size of the repeated chunk before compression.
const CHUNK_BYTES: usize = 1 << 20;
/// Most a bomb may add to the peak resident memory.
const MAX_GROWTH_BYTES: u64 = 100 << 20;
/// Most CPU time a bomb may take to be refused.
const MAX_CPU_SECONDS: f64 = 1.0;
/// Most wall-clock time (loose: the machine may be shared).
const MAX_WALL_SECONDS: f64 = 4.0;
/// The environment variable naming the case a child runs.
const CASE_VAR: &str = "CACTUS_MESH_BOMB_CASE";

/// Raw deflate of `data` ending in a full flush (byte-aligned, no references back).
fn deflate_full_flush(data: &[u8]) -> Vec<u8> {
    let mut c = Compress::new(Compression::best(), false);
    let mut out = Vec::with_capacity(data.len() + 1024);
    c.compress_vec(data, &mut out, FlushCompress::Full)
        .expect("deflate");
    assert_eq!(
        c.total_in(),
        data.len() as u64,
        "deflate took all the input"
    );
    out
}

/// One gzip member holding `prefix` and then `chunk` `copies` times.
fn gzip_repeated(prefix: &[u8], chunk: &[u8], copies: usize) -> Vec<u8> {
    let mut out = vec![0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 0xff];
    if !prefix.is_empty() {
        out.extend_from_slice(&deflate_full_flush(prefix));
    }
    let block = deflate_full_flush(chunk);
    let mut crc = Crc::new();
    crc.update(prefix);
    let mut chunk_crc = Crc::new();
    chunk_crc.update(chunk);
    out.reserve(block.len() * copies + 16);
    for _ in 0..copies {
        out.extend_from_slice(&block);
        crc.combine(&chunk_crc);
    }
    let mut last = Compress::new(Compression::best(), false);
    last.compress_vec(&[], &mut out, FlushCompress::Finish)
        .expect("final block");
    out.extend_from_slice(&crc.sum().to_le_bytes());
    out.extend_from_slice(&crc.amount().to_le_bytes());
    out
}

/// A gzip bomb: `prefix`, then `record` repeated up to [`BOMB_BYTES`].
fn bomb(prefix: &[u8], record: &[u8]) -> Vec<u8> {
    let chunk = record.repeat(CHUNK_BYTES / record.len());
    gzip_repeated(prefix, &chunk, (BOMB_BYTES - prefix.len()) / chunk.len())
}

/// A PLY header with 3 float vertices and `faces` faces of `list uchar int`.
fn ply_header(encoding: &str, faces: u64) -> String {
    format!(
        "ply\nformat {encoding} 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face {faces}\nproperty list uchar int vertex_indices\nend_header\n"
    )
}

/// A binary little-endian PLY's header and its 3 vertices.
fn ply_binary_prefix(faces: u64) -> Vec<u8> {
    let mut p = ply_header("binary_little_endian", faces).into_bytes();
    for v in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        for c in v {
            p.extend_from_slice(&c.to_le_bytes());
        }
    }
    p
}

/// A binary PLY face record with `corners` corners cycling over 0, 1, 2.
fn ply_binary_face(corners: u8) -> Vec<u8> {
    let mut r = vec![corners];
    for k in 0..corners as i32 {
        r.extend_from_slice(&(k % 3).to_le_bytes());
    }
    r
}

/// A binary STL's 84-byte header claiming `triangles`.
fn stl_binary_prefix(triangles: u32) -> Vec<u8> {
    let mut p = b"binary bomb".to_vec();
    p.resize(80, b' ');
    p.extend_from_slice(&triangles.to_le_bytes());
    p
}

/// A binary STL record: normal, three corners, attribute count.
fn stl_binary_record() -> Vec<u8> {
    let mut r = Vec::with_capacity(50);
    for c in [
        0.0f32, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0,
    ] {
        r.extend_from_slice(&c.to_le_bytes());
    }
    r.extend_from_slice(&[0, 0]);
    r
}

const FACET: &[u8] = b"facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\n";

/// The tighter limits of the second set: ratio check off, 1M vertices and
/// triangles, 64 MiB decompressed.
fn streaming_limits() -> Limits {
    Limits {
        max_expansion_ratio: 0,
        max_vertices: 1_000_000,
        max_triangles: 1_000_000,
        max_decompressed_bytes: 64 << 20,
        ..Limits::default()
    }
}

/// What a case must end with: a [`MeshError::DecompressionBomb`], or a
/// [`MeshError::LimitExceeded`] of this setting.
#[derive(Clone, Copy, Debug)]
enum Expect {
    Bomb,
    Limit(&'static str),
}

/// One bomb: file name, bytes, limits and the expected error.
struct Case {
    file: &'static str,
    bytes: Vec<u8>,
    limits: Limits,
    expect: Expect,
}

/// Every case's name.
const CASES: [&str; 16] = [
    "default/obj_vertices",
    "default/obj_faces",
    "default/off",
    "default/ply_ascii",
    "default/ply_binary",
    "default/stl_ascii",
    "default/stl_binary",
    "streaming/obj_vertices",
    "streaming/obj_faces",
    "streaming/obj_comments",
    "streaming/obj_endless_line",
    "streaming/off_polygons",
    "streaming/ply_ascii_polygons",
    "streaming/ply_binary_polygons",
    "streaming/stl_ascii",
    "streaming/stl_binary",
];

/// Builds case `name`.
fn case(name: &str) -> Case {
    let three = b"v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let off_head = |faces: u64| format!("OFF\n3 {faces} 0\n0 0 0\n1 0 0\n0 1 0\n");
    let ply_ascii_prefix = |faces: u64| ply_header("ascii", faces) + "0 0 0\n1 0 0\n0 1 0\n";
    let (file, bytes, expect) = match name {
        // Headers claim the default maximum counts, so only the data can stop them.
        "default/obj_vertices" => ("bomb.obj.gz", bomb(b"", b"v 0 0 0\n"), Expect::Bomb),
        "default/obj_faces" => ("bomb.obj.gz", bomb(three, b"f 1 2 3\n"), Expect::Bomb),
        "default/off" => (
            "bomb.off.gz",
            bomb(off_head(6_000_000).as_bytes(), b"3 0 1 2\n"),
            Expect::Bomb,
        ),
        "default/ply_ascii" => (
            "bomb.ply.gz",
            bomb(ply_ascii_prefix(6_000_000).as_bytes(), b"3 0 1 2\n"),
            Expect::Bomb,
        ),
        "default/ply_binary" => (
            "bomb.ply.gz",
            bomb(&ply_binary_prefix(6_000_000), &ply_binary_face(3)),
            Expect::Bomb,
        ),
        "default/stl_ascii" => ("bomb.stl.gz", bomb(b"solid bomb\n", FACET), Expect::Bomb),
        "default/stl_binary" => (
            "bomb.stl.gz",
            bomb(&stl_binary_prefix(6_000_000), &stl_binary_record()),
            Expect::Bomb,
        ),
        "streaming/obj_vertices" => (
            "bomb.obj.gz",
            bomb(b"", b"v 0 0 0\n"),
            Expect::Limit("max_vertices"),
        ),
        "streaming/obj_faces" => (
            "bomb.obj.gz",
            bomb(three, b"f 1 2 3\n"),
            Expect::Limit("max_triangles"),
        ),
        "streaming/obj_comments" => (
            "bomb.obj.gz",
            bomb(three, b"# nothing to see here\n"),
            Expect::Limit("max_decompressed_bytes"),
        ),
        "streaming/obj_endless_line" => (
            "bomb.obj.gz",
            bomb(b"v 0 0 0\nf", b" 1"),
            Expect::Limit("max_line_bytes"),
        ),
        // Within the face limit, but each polygon makes 7 triangles.
        "streaming/off_polygons" => (
            "bomb.off.gz",
            bomb(off_head(1_000_000).as_bytes(), b"9 0 1 2 0 1 2 0 1 2\n"),
            Expect::Limit("max_triangles"),
        ),
        "streaming/ply_ascii_polygons" => (
            "bomb.ply.gz",
            bomb(
                ply_ascii_prefix(1_000_000).as_bytes(),
                b"9 0 1 2 0 1 2 0 1 2\n",
            ),
            Expect::Limit("max_triangles"),
        ),
        "streaming/ply_binary_polygons" => (
            "bomb.ply.gz",
            bomb(&ply_binary_prefix(1_000_000), &ply_binary_face(9)),
            Expect::Limit("max_triangles"),
        ),
        "streaming/stl_ascii" => (
            "bomb.stl.gz",
            bomb(b"solid bomb\n", FACET),
            Expect::Limit("max_decompressed_bytes"),
        ),
        // 1M triangles as claimed, then gigabytes more.
        "streaming/stl_binary" => (
            "bomb.stl.gz",
            bomb(&stl_binary_prefix(1_000_000), &stl_binary_record()),
            Expect::Limit("max_decompressed_bytes"),
        ),
        other => panic!("no bomb case {other}"),
    };
    let limits = if name.starts_with("default/") {
        Limits::default()
    } else {
        streaming_limits()
    };
    Case {
        file,
        bytes,
        limits,
        expect,
    }
}

/// A `kB` field of `/proc/self/status`, in bytes.
fn status_bytes(field: &str) -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with(field))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// CPU time (user + system) of this process in seconds, from `/proc/self/stat`
/// (clock ticks of 1/100 s).
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 1..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let utime: u64 = fields.get(11)?.parse().ok()?;
    let stime: u64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) as f64 / 100.0)
}

/// Loads the case named by [`CASE_VAR`] and checks its error, time and memory.
#[test]
#[ignore = "a child process of bombs_end_fast_with_bounded_memory"]
fn bomb_child() {
    let Ok(name) = std::env::var(CASE_VAR) else {
        return;
    };
    let c = case(&name);
    let compressed = c.bytes.len();
    // Restart the peak at the current size (Linux 4.0+), so generation does not count.
    let reset = std::fs::write("/proc/self/clear_refs", "5").is_ok();
    let base = if reset {
        status_bytes("VmRSS")
    } else {
        status_bytes("VmHWM")
    };
    let cpu0 = cpu_seconds();
    let t = Instant::now();
    let result = load_bytes_with(c.file, &c.bytes, &c.limits);
    let wall = t.elapsed().as_secs_f64();
    let cpu = cpu_seconds().zip(cpu0).map(|(b, a)| b - a);
    let growth = status_bytes("VmHWM")
        .zip(base)
        .map(|(peak, base)| peak.saturating_sub(base));
    let e = match result {
        Ok(l) => panic!("{name}: loaded {:?}", l.report),
        Err(e) => e,
    };
    let msg = e.to_string();
    println!(
        "BOMB {name}: {:.1} MB gzip; refused in {:.0} ms ({} ms CPU), peak memory +{} MB: {msg}",
        compressed as f64 / 1e6,
        wall * 1e3,
        cpu.map_or("?".into(), |s| format!("{:.0}", s * 1e3)),
        growth.map_or("?".into(), |g| format!("{:.1}", g as f64 / 1e6)),
    );
    match c.expect {
        Expect::Bomb => assert!(
            matches!(e, MeshError::DecompressionBomb { ratio: 100, .. }),
            "{name}: {e:?}"
        ),
        Expect::Limit(setting) => {
            assert!(
                matches!(e, MeshError::LimitExceeded { setting: s, .. } if s == setting),
                "{name}: {e:?}"
            );
            assert!(msg.contains(setting), "{name}: {msg}");
        }
    }
    assert!(!msg.contains('\n'), "{name}: one line");
    assert!(wall < MAX_WALL_SECONDS, "{name}: took {wall:.2} s");
    if let Some(cpu) = cpu {
        assert!(cpu < MAX_CPU_SECONDS, "{name}: took {cpu:.2} s of CPU");
    }
    if let Some(growth) = growth {
        assert!(
            growth < MAX_GROWTH_BYTES,
            "{name}: peak memory grew by {growth} bytes"
        );
    }
}

#[test]
fn bombs_end_fast_with_bounded_memory() {
    let exe = std::env::current_exe().expect("test binary");
    let mut failures = Vec::new();
    for name in CASES {
        let out = std::process::Command::new(&exe)
            .args(["--ignored", "--exact", "bomb_child", "--nocapture"])
            .args(["--test-threads", "1"])
            .env(CASE_VAR, name)
            .output()
            .expect("child runs");
        let stdout = String::from_utf8_lossy(&out.stdout);
        let stderr = String::from_utf8_lossy(&out.stderr);
        let line = stdout
            .lines()
            .find_map(|l| l.find("BOMB ").map(|i| &l[i..]))
            .unwrap_or("(no result line)");
        println!("{line}");
        let ran = stdout.contains("1 passed");
        if !out.status.success() || !ran {
            failures.push(format!("{name}:\n{stdout}\n{stderr}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_bomb_builder_makes_valid_gzip() {
    let gz = gzip_repeated(b"head\n", b"0123456789", 1000);
    let want = [b"head\n".to_vec(), b"0123456789".repeat(1000)].concat();
    assert_eq!(cactus_mesh::gunzip(&gz).expect("valid gzip"), want);
    for name in CASES {
        let c = case(name);
        assert!(c.bytes.len() < 16 << 20, "{name}: {} bytes", c.bytes.len());
    }
}

/// gzip of `data` (one member, compressed for real).
fn gzip(data: &[u8]) -> Vec<u8> {
    use std::io::Write;
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), Compression::fast());
    enc.write_all(data).expect("gzip");
    enc.finish().expect("gzip")
}

#[test]
fn a_header_past_the_memory_budget_is_refused_before_its_data() {
    // Counts within the count limits, but a mesh that size would not fit 1 GB; gzip
    // hides the file's length until the stream ends (past the first window read here),
    // so only the budget can refuse the claim up front.
    let limits = Limits {
        memory_budget_bytes: 1_000_000_000,
        ..Limits::default()
    };
    let mut text = b"OFF\n2000000 4000000 0\n".to_vec();
    text.extend(b"0 0 0\n".repeat(200_000));
    let off = gzip(&text);
    let e = load_bytes_with("big.off.gz", &off, &limits).unwrap_err();
    assert!(
        matches!(
            e,
            MeshError::OverBudget {
                vertices: 2_000_000,
                triangles: 4_000_000,
                estimate: 1_200_000_000,
                budget: 1_000_000_000,
                ..
            }
        ),
        "{e:?}"
    );
    let msg = e.to_string();
    assert!(
        msg.contains("1.20 GB") && msg.contains("budget of 1.00 GB"),
        "{msg}"
    );
    assert!(msg.contains("CACTUS_MEMORY_BUDGET_BYTES"), "{msg}");
    // The same counts as they arrive, from an OBJ with no header.
    let limits = Limits {
        memory_budget_bytes: 100 * cactus_mesh::BYTES_PER_VERTEX,
        ..Limits::default()
    };
    let obj = "v 0 0 0\n".repeat(200);
    let e = load_bytes_with("many.obj", obj.as_bytes(), &limits).unwrap_err();
    assert!(
        matches!(
            e,
            MeshError::OverBudget {
                vertices: 101,
                triangles: 0,
                ..
            }
        ),
        "{e:?}"
    );
}

/// Loads a 3-vertex OBJ under the limits of the environment (see the next test).
#[test]
#[ignore = "a child process of environment_variables_set_the_limits"]
fn env_child() {
    let e = cactus_mesh::load_bytes("t.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
        .expect_err("past CACTUS_MAX_VERTICES=2");
    println!("ENV {e}");
    assert!(
        matches!(
            e,
            MeshError::LimitExceeded {
                limit: 2,
                setting: "max_vertices",
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn environment_variables_set_the_limits() {
    let out = std::process::Command::new(std::env::current_exe().expect("test binary"))
        .args(["--ignored", "--exact", "env_child", "--nocapture"])
        .env("CACTUS_MAX_VERTICES", "2")
        .output()
        .expect("child runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && stdout.contains("1 passed"),
        "{stdout}"
    );
    assert!(stdout.contains("natively CACTUS_MAX_VERTICES"), "{stdout}");
}
