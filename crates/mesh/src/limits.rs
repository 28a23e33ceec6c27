//! Size limits of the loader, so that a hostile or broken file fails with a message
//! naming the limit instead of exhausting memory or time.
//!
//! Every limit is checked while the file is read (decompressed and parsed as one
//! stream), so a file past one is refused as soon as it reaches it, with memory
//! bounded by the limits themselves. The defaults ([`Limits::default`]) are sized for a
//! browser tab (4 GiB of wasm32 memory, shared by the mesh, its GPU copies and the
//! solver); natively [`Limits::from_env`] lets each one be raised or lowered through
//! an environment variable named after its field (`CACTUS_MAX_VERTICES`, ...), which
//! [`crate::load_path`] and [`crate::load_bytes`] read. Loads with explicit limits go
//! through [`crate::load_path_with`] and [`crate::load_bytes_with`].

use crate::error::MeshError;

/// Default of [`Limits::max_vertices`] (3 million): 72 MB of positions while parsing,
/// about 1.7 GB once solved (see [`crate::working_set_bytes`]).
pub const MAX_VERTICES: u64 = 3_000_000;

/// Default of [`Limits::max_triangles`] (6 million, after polygons are triangulated):
/// twice the vertices, as in a closed mesh.
pub const MAX_TRIANGLES: u64 = 6_000_000;

/// Default of [`Limits::max_face_corners`] (1 million).
pub const MAX_FACE_CORNERS: u64 = 1_000_000;

/// Default of [`Limits::max_line_bytes`] (32 MiB): a polygon with
/// [`MAX_FACE_CORNERS`] corners written as OBJ `v/vt/vn` triples fits.
pub const MAX_LINE_BYTES: u64 = 32 << 20;

/// Default of [`Limits::max_decompressed_bytes`] (2 GiB): an ASCII STL of
/// [`MAX_TRIANGLES`] triangles fits, the largest of the formats.
pub const MAX_DECOMPRESSED_BYTES: u64 = 2 << 30;

/// Default of [`Limits::max_expansion_ratio`]: gzip data may expand 100-fold. Mesh
/// files compress 1.5 to 4 times; a decompression bomb expands up to 1032 times.
pub const MAX_EXPANSION_RATIO: u64 = 100;

/// Decompressed bytes a gzip stream may produce before
/// [`Limits::max_expansion_ratio`] applies (4 MiB), so small, very regular files
/// are never refused. Small enough that what a bomb's text is parsed into before the
/// check stops it stays small: at 16 MiB, an OBJ of `v 0 0 0` lines had made 2M
/// vertices (a 96 MB peak in the browser) by then.
pub const EXPANSION_GRACE_BYTES: u64 = 4 << 20;

/// Default of [`Limits::memory_budget_bytes`] (2 GiB): the estimated working set of
/// a loaded mesh (see [`crate::working_set_bytes`]) may not exceed it. A mesh at
/// [`MAX_VERTICES`] and [`MAX_TRIANGLES`] fits (1.8 GB), and a 4 GiB wasm32 tab keeps
/// room for what the estimate leaves out (egui, the picking BVH, the solver's other
/// arrays). Raising the counts natively may need a larger budget too.
pub const MEMORY_BUDGET_BYTES: u64 = 2 << 30;

/// Largest coordinate magnitude accepted (model units). Beyond it, squared lengths in
/// the solver would overflow `f64`.
pub const MAX_ABS_COORDINATE: f64 = 1e30;

/// Most vertices any setting allows: indices are 32-bit.
pub const VERTEX_CEILING: u64 = u32::MAX as u64;

/// Most triangles any setting allows: half-edge ids (3 × triangle + corner) are
/// 32-bit.
pub const TRIANGLE_CEILING: u64 = (u32::MAX / 3) as u64;

/// The loader's limits. Each field names the setting in error messages; natively the
/// environment variable `CACTUS_` + the field name in capitals overrides it
/// ([`Limits::from_env`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Most vertices a mesh may have (at most [`VERTEX_CEILING`]).
    pub max_vertices: u64,
    /// Most triangles a mesh may have after polygons are triangulated (at most
    /// [`TRIANGLE_CEILING`]).
    pub max_triangles: u64,
    /// Most corners one polygon may have.
    pub max_face_corners: u64,
    /// Longest line a text format may have, in bytes (a line is held whole while it
    /// is parsed).
    pub max_line_bytes: u64,
    /// Most bytes a file may hold once decompressed (the file itself when it is not
    /// compressed).
    pub max_decompressed_bytes: u64,
    /// Most decompressed bytes per compressed byte once a gzip stream has produced
    /// [`EXPANSION_GRACE_BYTES`]; 0 turns the check off.
    pub max_expansion_ratio: u64,
    /// Largest estimated working set of the loaded mesh, in bytes (see
    /// [`crate::working_set_bytes`]).
    pub memory_budget_bytes: u64,
}

impl Default for Limits {
    /// The browser-sized defaults: [`MAX_VERTICES`], [`MAX_TRIANGLES`], ...
    fn default() -> Self {
        Limits {
            max_vertices: MAX_VERTICES,
            max_triangles: MAX_TRIANGLES,
            max_face_corners: MAX_FACE_CORNERS,
            max_line_bytes: MAX_LINE_BYTES,
            max_decompressed_bytes: MAX_DECOMPRESSED_BYTES,
            max_expansion_ratio: MAX_EXPANSION_RATIO,
            memory_budget_bytes: MEMORY_BUDGET_BYTES,
        }
    }
}

/// Each setting: field name and accessor, in declaration order.
type Field = (&'static str, fn(&mut Limits) -> &mut u64);
const FIELDS: [Field; 7] = [
    ("max_vertices", |l| &mut l.max_vertices),
    ("max_triangles", |l| &mut l.max_triangles),
    ("max_face_corners", |l| &mut l.max_face_corners),
    ("max_line_bytes", |l| &mut l.max_line_bytes),
    ("max_decompressed_bytes", |l| &mut l.max_decompressed_bytes),
    ("max_expansion_ratio", |l| &mut l.max_expansion_ratio),
    ("memory_budget_bytes", |l| &mut l.memory_budget_bytes),
];

impl Limits {
    /// The defaults, each overridden by its environment variable when set (natively;
    /// on wasm32 the defaults). A value is a whole number, optionally with `_`
    /// separators and a suffix `k`, `M`, `G` (powers of 1000) or `Ki`, `Mi`, `Gi`
    /// (powers of 1024), e.g. `CACTUS_MEMORY_BUDGET_BYTES=8Gi`,
    /// `CACTUS_MAX_VERTICES=20M`.
    ///
    /// Errors: [`MeshError::BadSetting`] for a value that is not such a number or is
    /// past [`VERTEX_CEILING`] / [`TRIANGLE_CEILING`].
    pub fn from_env() -> Result<Limits, MeshError> {
        if cfg!(target_arch = "wasm32") {
            return Ok(Limits::default());
        }
        Limits::from_vars(|name| std::env::var(name).ok())
    }

    /// Like [`Limits::from_env`], reading variables through `var` (for tests).
    pub fn from_vars(var: impl Fn(&str) -> Option<String>) -> Result<Limits, MeshError> {
        let mut limits = Limits::default();
        for (field, get) in FIELDS {
            let name = env_name(field);
            if let Some(text) = var(&name) {
                let value = parse_amount(&text).ok_or_else(|| MeshError::BadSetting {
                    msg: format!(
                        "{name}={text:?} is not a whole number (such as 5000000, 5_000_000, 5M or 4Gi)"
                    ),
                })?;
                *get(&mut limits) = value;
            }
        }
        limits.check()?;
        Ok(limits)
    }

    /// Checks the counts against the ceilings that 32-bit indices impose.
    pub(crate) fn check(&self) -> Result<(), MeshError> {
        for (field, value, ceiling) in [
            ("max_vertices", self.max_vertices, VERTEX_CEILING),
            ("max_triangles", self.max_triangles, TRIANGLE_CEILING),
        ] {
            if value > ceiling {
                return Err(MeshError::BadSetting {
                    msg: format!(
                        "{field} = {value} ({}) is past the ceiling of {ceiling} that 32-bit indices allow",
                        env_name(field)
                    ),
                });
            }
        }
        Ok(())
    }
}

/// The environment variable of a [`Limits`] field: `CACTUS_` + the name in capitals.
pub(crate) fn env_name(field: &str) -> String {
    format!("CACTUS_{}", field.to_ascii_uppercase())
}

/// `5000000`, `5_000_000`, `5M`, `4Gi`, ... as a number; `None` when malformed or
/// past `u64`.
fn parse_amount(text: &str) -> Option<u64> {
    let t = text.trim().replace('_', "");
    let digits = t.find(|c: char| !c.is_ascii_digit()).unwrap_or(t.len());
    let (number, suffix) = t.split_at(digits);
    let scale: u64 = match suffix {
        "" => 1,
        "k" | "K" => 1_000,
        "M" => 1_000_000,
        "G" => 1_000_000_000,
        "Ki" => 1 << 10,
        "Mi" => 1 << 20,
        "Gi" => 1 << 30,
        _ => return None,
    };
    number.parse::<u64>().ok()?.checked_mul(scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vars(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let pairs: Vec<(String, String)> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |name| {
            pairs
                .iter()
                .find(|(k, _)| k == name)
                .map(|(_, v)| v.clone())
        }
    }

    #[test]
    fn amounts_accept_separators_and_suffixes() {
        assert_eq!(parse_amount("5000000"), Some(5_000_000));
        assert_eq!(parse_amount(" 5_000_000 "), Some(5_000_000));
        assert_eq!(parse_amount("20M"), Some(20_000_000));
        assert_eq!(parse_amount("3k"), Some(3_000));
        assert_eq!(parse_amount("4Gi"), Some(4 << 30));
        assert_eq!(parse_amount("512Mi"), Some(512 << 20));
        for bad in [
            "",
            "M",
            "-1",
            "1.5G",
            "12 MB",
            "99999999999999999999",
            "20000000000G",
        ] {
            assert_eq!(parse_amount(bad), None, "{bad:?}");
        }
    }

    #[test]
    fn variables_override_their_field_only() {
        let l = Limits::from_vars(vars(&[
            ("CACTUS_MAX_VERTICES", "20M"),
            ("CACTUS_MEMORY_BUDGET_BYTES", "16Gi"),
            ("CACTUS_MAX_EXPANSION_RATIO", "0"),
        ]))
        .unwrap();
        assert_eq!(
            l,
            Limits {
                max_vertices: 20_000_000,
                memory_budget_bytes: 16 << 30,
                max_expansion_ratio: 0,
                ..Limits::default()
            }
        );
        assert_eq!(Limits::from_vars(|_| None).unwrap(), Limits::default());
    }

    #[test]
    fn bad_values_name_the_variable() {
        let e = Limits::from_vars(vars(&[("CACTUS_MAX_TRIANGLES", "lots")])).unwrap_err();
        assert!(matches!(e, MeshError::BadSetting { .. }));
        assert!(
            e.to_string().contains("CACTUS_MAX_TRIANGLES=\"lots\""),
            "{e}"
        );
        let e = Limits::from_vars(vars(&[("CACTUS_MAX_VERTICES", "5G")])).unwrap_err();
        assert!(
            e.to_string().contains("past the ceiling of 4294967295"),
            "{e}"
        );
    }
}
