//! Loading a mesh from bytes or a path: decompress, detect, parse, validate, repair,
//! as one stream: the parser reads the file (decompressed as it goes) through a
//! window, never all of it at once, and checks every limit as the data arrives.

use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::Path;

use crate::error::{Location, MeshError};
use crate::format::{self, DETECT_BYTES, Format};
use crate::gz::{GzReader, size_hint};
use crate::input::Input;
use crate::limits::Limits;
use crate::parse;
use crate::report::Report;
use crate::trimesh::TriMesh;
use crate::validate::validate_and_repair;

/// A successfully loaded (and repaired) mesh with its report.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The mesh: positions in file order (never renumbered), triangles after repair.
    pub mesh: TriMesh,
    /// Counts, repairs and warnings.
    pub report: Report,
    /// The format the content was parsed as.
    pub format: Format,
    /// Whether the input was gzip-compressed.
    pub gzipped: bool,
}

/// Loads a mesh from the bytes of a file called `name`, under [`Limits::from_env`].
///
/// `name` is only a hint (its extension, looking through `.gz`); the content decides
/// the format (see [`format::detect`]). Gzip input is recognised by its magic number
/// and parsed as it decompresses.
pub fn load_bytes(name: &str, bytes: &[u8]) -> Result<Loaded, MeshError> {
    load_bytes_with(name, bytes, &Limits::from_env()?)
}

/// [`load_bytes`] under explicit `limits`.
pub fn load_bytes_with(name: &str, bytes: &[u8], limits: &Limits) -> Result<Loaded, MeshError> {
    limits.check()?;
    if format::is_gzip(bytes) {
        load_gzip(name, bytes, bytes, limits)
    } else {
        check_file_size(bytes.len() as u64, limits)?;
        load_input(name, Input::from_slice(bytes), false, limits)
    }
}

/// Loads gzip `bytes` of `name`, read through `compressed` (the same bytes, or a reader
/// of them that reports progress).
pub(crate) fn load_gzip(
    name: &str,
    bytes: &[u8],
    compressed: impl std::io::BufRead,
    limits: &Limits,
) -> Result<Loaded, MeshError> {
    let tail = bytes.len().checked_sub(4).map_or([0; 4], |i| {
        [bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]
    });
    let hint = size_hint(bytes.len() as u64, tail);
    let input = Input::from_reader(GzReader::new(compressed, limits), None, hint);
    load_input(name, input, true, limits)
}

/// Reads and loads the file at `path` (see [`load_bytes`]), streaming it from disk.
pub fn load_path(path: &Path) -> Result<Loaded, MeshError> {
    load_path_with(path, &Limits::from_env()?)
}

/// [`load_path`] under explicit `limits`.
pub fn load_path_with(path: &Path, limits: &Limits) -> Result<Loaded, MeshError> {
    limits.check()?;
    let io = |e: std::io::Error| MeshError::Io { msg: e.to_string() };
    let mut file = File::open(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut magic = [0u8; 2];
    let gzipped = len >= 2 && {
        file.read_exact(&mut magic).map_err(io)?;
        format::is_gzip(&magic)
    };
    if gzipped {
        let mut tail = [0u8; 4];
        if len >= 4 {
            file.seek(SeekFrom::End(-4)).map_err(io)?;
            file.read_exact(&mut tail).map_err(io)?;
        }
        file.seek(SeekFrom::Start(0)).map_err(io)?;
        let compressed = BufReader::with_capacity(1 << 16, file);
        let input = Input::from_reader(
            GzReader::new(compressed, limits),
            None,
            size_hint(len, tail),
        );
        load_input(&name, input, true, limits)
    } else {
        check_file_size(len, limits)?;
        file.seek(SeekFrom::Start(0)).map_err(io)?;
        load_input(
            &name,
            Input::from_reader(file, Some(len), None),
            false,
            limits,
        )
    }
}

/// Fails when an uncompressed file is past `max_decompressed_bytes`.
pub(crate) fn check_file_size(len: u64, limits: &Limits) -> Result<(), MeshError> {
    if len > limits.max_decompressed_bytes {
        return Err(MeshError::LimitExceeded {
            at: Location::File,
            what: "file size in bytes".into(),
            value: len,
            limit: limits.max_decompressed_bytes,
            setting: "max_decompressed_bytes",
        });
    }
    Ok(())
}

/// Detects the format from the start of `input` (the name's extension as a fallback),
/// then parses, validates and repairs it.
pub(crate) fn load_input(
    name: &str,
    mut input: Input,
    gzipped: bool,
    limits: &Limits,
) -> Result<Loaded, MeshError> {
    input.fill(DETECT_BYTES)?;
    // A head of whitespace grows until something else shows (bounded like a line).
    while input.window().iter().all(|b| b.is_ascii_whitespace()) {
        let seen = input.window().len();
        if input.is_eof() {
            return Err(MeshError::Empty);
        }
        if seen as u64 > limits.max_line_bytes {
            break;
        }
        input.fill(2 * seen)?;
    }
    let hinted = Format::from_file_name(name);
    let head = input.window();
    let format = match format::detect_head(head, input.len_hint()).or(hinted) {
        Some(f) => f,
        None => {
            let shown: String = head[..head.len().min(16)]
                .iter()
                .map(|&b| {
                    if b.is_ascii_graphic() || b == b' ' {
                        (b as char).to_string()
                    } else {
                        format!("\\x{b:02x}")
                    }
                })
                .collect();
            return Err(MeshError::UnknownFormat {
                detail: format!("file starts with \"{shown}\""),
            });
        }
    };
    let mut loaded = parse_and_repair(format, input, limits)?;
    loaded.gzipped = gzipped;
    if let Some(h) = hinted
        && h != format
    {
        loaded.report.warnings.insert(
            0,
            format!(
                "the file name says {} but the content is {}; read as {}",
                h.name().to_uppercase(),
                format.name().to_uppercase(),
                format.name().to_uppercase()
            ),
        );
    }
    Ok(loaded)
}

/// Parses uncompressed `bytes` as `format` (no detection), then validates and
/// repairs like [`load_bytes`]. For "open as" and for fuzzing one parser.
pub fn load_bytes_as(format: Format, bytes: &[u8]) -> Result<Loaded, MeshError> {
    let limits = Limits::from_env()?;
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(MeshError::Empty);
    }
    check_file_size(bytes.len() as u64, &limits)?;
    parse_and_repair(format, Input::from_slice(bytes), &limits)
}

/// Parses `input` as `format`, then validates and repairs.
fn parse_and_repair(format: Format, input: Input, limits: &Limits) -> Result<Loaded, MeshError> {
    let parsed = match format {
        Format::Obj => parse::obj::parse(input, limits)?,
        Format::Off => parse::off::parse(input, limits)?,
        Format::Ply => parse::ply::parse(input, limits)?,
        Format::Stl => parse::stl::parse(input, limits)?,
    };
    let mut mesh = TriMesh {
        positions: parsed.positions,
        triangles: parsed.triangles,
    };
    if mesh.triangles.is_empty() && parsed.short_faces_dropped == 0 {
        return Err(MeshError::NoTriangles {
            detail: format!(
                "the {} file has {} vertices and no faces",
                format.name().to_uppercase(),
                mesh.positions.len()
            ),
        });
    }
    let mut report = validate_and_repair(&mut mesh)?;
    report.polygons_triangulated = parsed.polygons_triangulated as usize;
    report.vertices_welded = parsed.vertices_welded as usize;
    report.repairs.short_faces_dropped = parsed.short_faces_dropped as usize;
    let mut warnings = parsed.warnings;
    warnings.append(&mut report.warnings);
    report.warnings = warnings;
    Ok(Loaded {
        mesh,
        report,
        format,
        gzipped: false,
    })
}

#[cfg(test)]
mod tests {
    use std::io::Write;

    use super::*;
    use crate::input::Trickle;

    /// Meshes in every format and encoding, with the awkward parts of each.
    fn samples() -> Vec<(&'static str, Vec<u8>)> {
        let demo = crate::demo::build("cactus").expect("demo").mesh;
        let written = |f: Format| write_or_panic(f, &demo);
        let mut binary_stl = b"binary".to_vec();
        binary_stl.resize(80, 0);
        binary_stl.extend((demo.triangles.len() as u32).to_le_bytes());
        for t in &demo.triangles {
            binary_stl.extend([0u8; 12]);
            for &v in t {
                for c in demo.positions[v as usize] {
                    binary_stl.extend((c as f32).to_le_bytes());
                }
            }
            binary_stl.extend([0u8; 2]);
        }
        let mut ascii_stl = String::from("solid demo\n");
        for t in &demo.triangles {
            ascii_stl.push_str("facet normal 0 0 0\n  outer loop\n");
            for &v in t {
                let p = demo.positions[v as usize];
                ascii_stl.push_str(&format!("    vertex {} {} {}\n", p[0], p[1], p[2]));
            }
            ascii_stl.push_str("  endloop\nendfacet\n");
        }
        ascii_stl.push_str("endsolid demo\n");
        let obj = "\u{feff}# quads, continuations, relative indices\r\nv 0 0 0\r\nv 1 0 0\nv 1 1 0\nv 0 1 \\\n 0\nv 0 0 1\nf 1 2 3 4\nf -5 -4 \\\n -1\ng x\nf 2/1/1 3/2/2 5/3/3\n";
        let ply_ascii = "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nelement tristrips 1\nproperty list int int vertex_indices\nelement junk 2\nproperty list uchar float v\nend_header\n0 0 0 1\n1 0 0 2\n0 1 0 3\n1 1 0 4\n0 0 1 5\n7 0 1 2 3 -1 0 4\n1 2.5\n0\n";
        let mut ply_be = b"ply\nformat binary_big_endian 1.0\nelement vertex 4\nproperty short x\nproperty list uchar float junk\nproperty int8 y\nproperty double z\nelement face 2\nproperty list uchar uint vertex_indices\nend_header\n".to_vec();
        for (x, y, z) in [(0i16, 0i8, 0.5f64), (2, 0, 0.5), (0, -3, 0.5), (2, -3, 1.0)] {
            ply_be.extend(x.to_be_bytes());
            ply_be.extend([1]);
            ply_be.extend(9.5f32.to_be_bytes());
            ply_be.extend(y.to_be_bytes());
            ply_be.extend(z.to_be_bytes());
        }
        for face in [[0u32, 1, 2], [1, 3, 2]] {
            ply_be.push(3);
            for i in face {
                ply_be.extend(i.to_be_bytes());
            }
        }
        vec![
            ("demo.obj", written(Format::Obj)),
            ("demo.off", written(Format::Off)),
            ("demo.ply", written(Format::Ply)),
            ("demo_binary.stl", binary_stl),
            ("demo_ascii.stl", ascii_stl.into_bytes()),
            ("awkward.obj", obj.as_bytes().to_vec()),
            ("strips.ply", ply_ascii.as_bytes().to_vec()),
            ("big_endian.ply", ply_be),
        ]
    }

    fn write_or_panic(f: Format, m: &TriMesh) -> Vec<u8> {
        crate::write(f, &m.positions, &m.triangles).expect("writes")
    }

    fn gzip(data: &[u8]) -> Vec<u8> {
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        enc.write_all(data).expect("gzip");
        enc.finish().expect("gzip")
    }

    /// The parts of a load result that must not depend on how the bytes arrive.
    fn summary(r: Result<Loaded, MeshError>) -> Result<(TriMesh, Report, Format), MeshError> {
        r.map(|l| (l.mesh, l.report, l.format))
    }

    #[test]
    fn every_way_of_reading_gives_the_same_mesh() {
        let limits = Limits::default();
        let dir = std::env::temp_dir().join(format!("cactus-mesh-load-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        for (name, bytes) in samples() {
            let from_memory = summary(load_bytes_with(name, &bytes, &limits));
            assert!(from_memory.is_ok(), "{name}: {from_memory:?}");
            let len = Some(bytes.len() as u64);
            let trickled = Input::from_reader(Trickle(&bytes), None, len);
            assert_eq!(
                summary(load_input(name, trickled, false, &limits)),
                from_memory,
                "{name} through a trickle"
            );
            let gz = gzip(&bytes);
            let from_gzip = load_bytes_with(&format!("{name}.gz"), &gz, &limits);
            assert!(from_gzip.as_ref().is_ok_and(|l| l.gzipped), "{name}.gz");
            assert_eq!(summary(from_gzip), from_memory, "{name}.gz");
            let gz_trickled = GzReader::new(std::io::BufReader::new(Trickle(&gz)), &limits);
            let input = Input::from_reader(gz_trickled, None, len);
            assert_eq!(
                summary(load_input(name, input, true, &limits)),
                from_memory,
                "{name}.gz through a trickle"
            );
            for (file, data) in [(name.to_string(), &bytes), (format!("{name}.gz"), &gz)] {
                let path = dir.join(&file);
                std::fs::write(&path, data).expect("write");
                assert_eq!(
                    summary(load_path_with(&path, &limits)),
                    from_memory,
                    "{file} from a file"
                );
            }
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn broken_files_fail_alike_from_memory_and_from_a_stream() {
        let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/broken");
        let limits = Limits::default();
        for entry in std::fs::read_dir(corpus).expect("corpus") {
            let path = entry.expect("entry").path();
            let name = path
                .file_name()
                .and_then(|n| n.to_str())
                .unwrap_or("")
                .to_string();
            if name.ends_with(".gz") || name.ends_with(".py") {
                continue;
            }
            let bytes = std::fs::read(&path).expect("read");
            let from_memory = summary(load_bytes_with(&name, &bytes, &limits));
            let len = Some(bytes.len() as u64);
            let streamed = Input::from_reader(Trickle(&bytes), len, len);
            assert_eq!(
                summary(load_input(&name, streamed, false, &limits)),
                from_memory,
                "{name}"
            );
        }
    }

    /// Found by the `gz` fuzz target: a gzip file of two members records only the
    /// second one's size, and that guess hid a binary STL (recognised by its size) with
    /// no name to go by. Once the stream ends within the detection window, its real
    /// length decides.
    #[test]
    fn a_binary_stl_in_a_multi_member_gzip_is_recognised_by_its_real_size() {
        let mut stl = vec![0u8; 80];
        stl.extend(2u32.to_le_bytes());
        for t in [
            [[0f32, 0., 0.], [1., 0., 0.], [0., 1., 0.]],
            [[1., 0., 0.], [1., 1., 0.], [0., 1., 0.]],
        ] {
            stl.extend([0u8; 12]);
            stl.extend(t.iter().flatten().flat_map(|c| c.to_le_bytes()));
            stl.extend([0u8; 2]);
        }
        let limits = Limits::default();
        let plain = summary(load_bytes_with("mesh", &stl, &limits));
        assert!(
            plain.as_ref().is_ok_and(|(_, _, f)| *f == Format::Stl),
            "{plain:?}"
        );
        let mut two_members = gzip(&stl[..100]);
        two_members.extend(gzip(&stl[100..]));
        assert_eq!(
            summary(load_bytes_with("mesh.gz", &two_members, &limits)),
            plain
        );
    }

    #[test]
    fn a_plain_file_past_the_size_limit_is_refused_before_reading() {
        let limits = Limits {
            max_decompressed_bytes: 10,
            ..Limits::default()
        };
        let e = load_bytes_with("t.obj", b"v 0 0 0\nv 1 0 0\n", &limits).unwrap_err();
        assert!(matches!(
            e,
            MeshError::LimitExceeded {
                value: 16,
                limit: 10,
                setting: "max_decompressed_bytes",
                ..
            }
        ));
    }

    #[test]
    fn limits_past_the_ceilings_are_refused() {
        let limits = Limits {
            max_triangles: u64::MAX,
            ..Limits::default()
        };
        let e = load_bytes_with("t.obj", b"v 0 0 0\n", &limits).unwrap_err();
        assert!(matches!(e, MeshError::BadSetting { .. }), "{e:?}");
    }
}
