//! The saved session: the mesh (rest shape and triangles), the scene (SCENE.json), the
//! exact current shape and the newest part of the undo history (its shapes within
//! [`HISTORY_BUDGET_BYTES`]), as one versioned, checksummed blob, so that a closed window or a
//! crash costs nothing (issue 18). The shell decides where it lives (a file in the
//! platform's data directory natively); this module only encodes and checks it.
//!
//! Layout, little endian:
//!
//! | bytes | what |
//! |---|---|
//! | 8 | magic `CACTUSSN` |
//! | 4 | format version ([`VERSION`]) |
//! | 8 | payload length |
//! | 8 | FNV-1a 64 checksum of the payload |
//! | … | payload: a u32 header length, the JSON header `{"mesh", "vertices", "triangles", "scene", "history"}`, then `rest_pos` and `cur_pos` (n × 3 f64 each), the triangles (m × 3 u32) and the history's shapes (n × 3 f64 each) |
//!
//! `history` is `{"undo": [step], "redo": [step], "shapes": count}`, oldest undo step
//! first and the next redo step last, each step `{"scene", "active", "shape"}`: its
//! constraints as SCENE.json, the active handle (or null), and the index of its shape
//! (or null). Steps share shapes as the editor's history does. Format 1 (no history)
//! still reads, with an empty history.
//!
//! Decoding checks every length and count against the bytes, the checksum, the indices
//! and that every coordinate is finite; it never panics, and a store that fails any check
//! is refused whole (no half restore).

use serde_json::{Value, json};

/// The format written by [`encode`]; format 1 (without history) still reads, newer
/// stores are refused as written by another version.
pub const VERSION: u32 = 2;

/// Bytes of undo-history shapes a saved session holds at most (the newest steps first):
/// 64 MiB, about 2.8 million vertices' worth of shapes.
pub const HISTORY_BUDGET_BYTES: usize = 64 << 20;
/// Undo and redo steps a saved session holds at most (the newest undo steps first, then
/// the redo steps): the store, written at every settled edit, stays small and its size
/// stops growing after a few edits.
pub const HISTORY_MAX_STEPS: usize = 16;

const MAGIC: &[u8; 8] = b"CACTUSSN";
const PREFIX: usize = 8 + 4 + 8 + 8;

/// What a saved session holds.
#[derive(Clone, Debug, PartialEq)]
pub struct SavedSession {
    /// The mesh's display name (its file or demo name).
    pub mesh_name: String,
    /// Rest positions, n × 3, model units.
    pub rest_pos: Vec<[f64; 3]>,
    /// The shape on screen, n × 3, model units (restored bit for bit).
    pub cur_pos: Vec<[f64; 3]>,
    /// Triangles, m × 3 indices into the positions.
    pub triangles: Vec<[u32; 3]>,
    /// The constraints and solver settings, as SCENE.json text.
    pub scene_json: String,
    /// The saved part of the undo history.
    pub history: SavedHistory,
}

/// One saved undo or redo step.
#[derive(Clone, Debug, PartialEq)]
pub struct SavedStep {
    /// Its constraints (static anchors, handles and their transforms) as SCENE.json.
    pub scene_json: String,
    /// The active handle.
    pub active_handle: Option<usize>,
    /// Index of its shape in [`SavedHistory::shapes`], if it has one.
    pub shape: Option<usize>,
}

/// The saved part of the undo history.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SavedHistory {
    /// Undo steps, oldest first.
    pub undo: Vec<SavedStep>,
    /// Redo steps, the next one last.
    pub redo: Vec<SavedStep>,
    /// The steps' shapes, n × 3 each, model units.
    pub shapes: Vec<Vec<[f64; 3]>>,
}

/// A history to encode, borrowed: steps as in [`SavedHistory`], shapes by reference.
#[derive(Clone, Debug, Default)]
pub struct HistoryView<'a> {
    /// Undo steps, oldest first.
    pub undo: Vec<SavedStep>,
    /// Redo steps, the next one last.
    pub redo: Vec<SavedStep>,
    /// The steps' shapes.
    pub shapes: Vec<&'a [[f64; 3]]>,
}

impl SavedHistory {
    /// This history as a [`HistoryView`].
    pub fn view(&self) -> HistoryView<'_> {
        HistoryView {
            undo: self.undo.clone(),
            redo: self.redo.clone(),
            shapes: self.shapes.iter().map(Vec::as_slice).collect(),
        }
    }
}

/// A session to encode, borrowed from wherever it lives (the document, or a
/// [`SavedSession`]): saving copies the shapes once, into the encoded bytes.
#[derive(Clone, Debug)]
pub struct SessionView<'a> {
    /// The mesh's display name.
    pub mesh_name: &'a str,
    /// Rest positions, n × 3, model units.
    pub rest_pos: &'a [[f64; 3]],
    /// The shape on screen, n × 3, model units.
    pub cur_pos: &'a [[f64; 3]],
    /// Triangles, m × 3.
    pub triangles: &'a [[u32; 3]],
    /// SCENE.json text.
    pub scene_json: &'a str,
    /// The undo history to save (the caller keeps it within [`HISTORY_BUDGET_BYTES`]).
    pub history: HistoryView<'a>,
}

impl SavedSession {
    /// This session as a [`SessionView`] for [`encode`].
    pub fn view(&self) -> SessionView<'_> {
        SessionView {
            mesh_name: &self.mesh_name,
            rest_pos: &self.rest_pos,
            cur_pos: &self.cur_pos,
            triangles: &self.triangles,
            scene_json: &self.scene_json,
            history: self.history.view(),
        }
    }
}

fn steps_json(steps: &[SavedStep]) -> Value {
    steps
        .iter()
        .map(|st| json!({"scene": st.scene_json, "active": st.active_handle, "shape": st.shape}))
        .collect()
}

/// FNV-1a, 64 bits: detects truncation and bit rot (not tampering).
fn checksum(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Encodes `s` (see the module docs for the layout).
pub fn encode(s: &SessionView<'_>) -> Vec<u8> {
    let header = json!({
        "mesh": s.mesh_name,
        "vertices": s.rest_pos.len(),
        "triangles": s.triangles.len(),
        "scene": s.scene_json,
        "history": {
            "undo": steps_json(&s.history.undo),
            "redo": steps_json(&s.history.redo),
            "shapes": s.history.shapes.len(),
        },
    })
    .to_string();
    let n = s.rest_pos.len();
    let shapes = s.history.shapes.len();
    // One buffer, written once: the prefix's length and checksum are filled in last
    // (a second copy of the payload would double the peak memory of a save).
    let payload_len = 4 + header.len() + 24 * n * (2 + shapes) + 12 * s.triangles.len();
    let mut out = Vec::with_capacity(PREFIX + payload_len);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&[0; 16]);
    out.extend_from_slice(&(header.len() as u32).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for p in s.rest_pos.iter().chain(s.cur_pos) {
        for c in p {
            out.extend_from_slice(&c.to_le_bytes());
        }
    }
    for t in s.triangles {
        for i in t {
            out.extend_from_slice(&i.to_le_bytes());
        }
    }
    for shape in &s.history.shapes {
        for p in *shape {
            for c in p {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
    }
    let len = (out.len() - PREFIX) as u64;
    let sum = checksum(&out[PREFIX..]);
    out[12..20].copy_from_slice(&len.to_le_bytes());
    out[20..28].copy_from_slice(&sum.to_le_bytes());
    out
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?))
}

fn u64_at(b: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(b.get(at..at + 8)?.try_into().ok()?))
}

fn points(bytes: &[u8]) -> Vec<[f64; 3]> {
    bytes
        .as_chunks::<24>()
        .0
        .iter()
        .map(|c| {
            std::array::from_fn(|k| {
                f64::from_le_bytes(c[8 * k..8 * k + 8].try_into().unwrap_or([0; 8]))
            })
        })
        .collect()
}

/// Decodes a store written by [`encode`]; the error says what is wrong (not a Cactus
/// session, an outdated version, truncated, a checksum mismatch, inconsistent counts).
pub fn decode(bytes: &[u8]) -> Result<SavedSession, String> {
    if bytes.get(..8) != Some(MAGIC.as_slice()) {
        return Err("not a Cactus session".into());
    }
    let version = u32_at(bytes, 8).ok_or("truncated")?;
    if version != VERSION && version != 1 {
        return Err(format!(
            "written by another version of Cactus (format {version}, this one reads {VERSION})"
        ));
    }
    let len = u64_at(bytes, 12).ok_or("truncated")?;
    let sum = u64_at(bytes, 20).ok_or("truncated")?;
    let payload = &bytes[PREFIX.min(bytes.len())..];
    if payload.len() as u64 != len {
        return Err(format!(
            "truncated or padded: {} payload bytes, the header says {len}",
            payload.len()
        ));
    }
    if checksum(payload) != sum {
        return Err("checksum mismatch (the store is damaged)".into());
    }
    let header_len = u32_at(payload, 0).ok_or("truncated header")? as usize;
    let header = payload
        .get(4..4usize.saturating_add(header_len))
        .ok_or("truncated header")?;
    let header: Value = serde_json::from_slice(header).map_err(|e| format!("bad header: {e}"))?;
    let count = |key: &str| {
        header
            .get(key)
            .and_then(Value::as_u64)
            .and_then(|v| usize::try_from(v).ok())
            .ok_or(format!("header without `{key}`"))
    };
    let (n, m) = (count("vertices")?, count("triangles")?);
    let text = |key: &str| {
        header
            .get(key)
            .and_then(Value::as_str)
            .map(str::to_owned)
            .ok_or(format!("header without `{key}`"))
    };
    let (mesh_name, scene_json) = (text("mesh")?, text("scene")?);
    let (undo, redo, shapes) = match header.get("history") {
        None if version == 1 => (Vec::new(), Vec::new(), 0),
        None => return Err("header without `history`".into()),
        Some(h) => {
            let shapes = h
                .get("shapes")
                .and_then(Value::as_u64)
                .and_then(|v| usize::try_from(v).ok())
                .ok_or("history without `shapes`")?;
            (steps(h, "undo", shapes)?, steps(h, "redo", shapes)?, shapes)
        }
    };
    let body = &payload[4 + header_len..];
    let want = shapes
        .checked_add(2)
        .and_then(|k| k.checked_mul(n))
        .and_then(|k| k.checked_mul(24))
        .and_then(|p| m.checked_mul(12).and_then(|t| p.checked_add(t)))
        .ok_or("counts overflow")?;
    if body.len() != want {
        return Err(format!(
            "{} bytes of shapes and triangles, {n} vertices and {m} triangles need {want}",
            body.len()
        ));
    }
    let rest_pos = points(&body[..24 * n]);
    let cur_pos = points(&body[24 * n..48 * n]);
    let triangles: Vec<[u32; 3]> = body[48 * n..48 * n + 12 * m]
        .as_chunks::<12>()
        .0
        .iter()
        .map(|c| {
            std::array::from_fn(|k| {
                u32::from_le_bytes([c[4 * k], c[4 * k + 1], c[4 * k + 2], c[4 * k + 3]])
            })
        })
        .collect();
    let shapes: Vec<Vec<[f64; 3]>> = body[48 * n + 12 * m..]
        .chunks(24 * n.max(1))
        .take(shapes)
        .map(points)
        .collect();
    if rest_pos
        .iter()
        .chain(&cur_pos)
        .chain(shapes.iter().flatten())
        .flatten()
        .any(|c| !c.is_finite())
    {
        return Err("a position is not finite".into());
    }
    if let Some(t) = triangles
        .iter()
        .find(|t| t.iter().any(|&i| i as usize >= n))
    {
        return Err(format!("triangle {t:?} indexes past the {n} vertices"));
    }
    if n == 0 || m == 0 {
        return Err("an empty mesh".into());
    }
    Ok(SavedSession {
        mesh_name,
        rest_pos,
        cur_pos,
        triangles,
        scene_json,
        history: SavedHistory { undo, redo, shapes },
    })
}

/// The steps under `key` of a history header, each checked: a scene text, an active
/// handle or null, a shape index below `shapes` or null.
fn steps(history: &Value, key: &str, shapes: usize) -> Result<Vec<SavedStep>, String> {
    let list = history
        .get(key)
        .and_then(Value::as_array)
        .ok_or(format!("history without `{key}`"))?;
    list.iter()
        .map(|st| {
            let scene_json = st
                .get("scene")
                .and_then(Value::as_str)
                .ok_or(format!("a `{key}` step without `scene`"))?
                .to_owned();
            let index = |field: &str| -> Result<Option<usize>, String> {
                match st.get(field) {
                    None | Some(Value::Null) => Ok(None),
                    Some(v) => v
                        .as_u64()
                        .and_then(|v| usize::try_from(v).ok())
                        .map(Some)
                        .ok_or(format!("a `{key}` step with a bad `{field}`")),
                }
            };
            let shape = index("shape")?;
            if shape.is_some_and(|i| i >= shapes) {
                return Err(format!("a `{key}` step names shape {shape:?} of {shapes}"));
            }
            Ok(SavedStep {
                scene_json,
                active_handle: index("active")?,
                shape,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> SavedSession {
        SavedSession {
            mesh_name: "dino.off".into(),
            rest_pos: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.3, 0.3, 1.0],
            ],
            cur_pos: vec![
                [0.1, -0.0, 1e-300],
                [1.0, 0.2, 0.0],
                [0.0, 1.0, f64::MIN_POSITIVE],
                [0.3, 0.1, 0.7],
            ],
            triangles: vec![[0, 1, 2], [0, 3, 1], [1, 3, 2], [2, 3, 0]],
            scene_json: r#"{"static":[0],"handles":[{"vertices":[3]}]}"#.into(),
            history: SavedHistory {
                undo: vec![
                    SavedStep {
                        scene_json: r#"{"static":[0]}"#.into(),
                        active_handle: None,
                        shape: Some(0),
                    },
                    SavedStep {
                        scene_json: r#"{"static":[0],"handles":[{"vertices":[3]}]}"#.into(),
                        active_handle: Some(0),
                        shape: Some(0),
                    },
                ],
                redo: vec![SavedStep {
                    scene_json: r#"{"static":[0,1],"handles":[{"vertices":[3]}]}"#.into(),
                    active_handle: Some(0),
                    shape: Some(1),
                }],
                shapes: vec![
                    vec![
                        [0.0, 0.0, 0.0],
                        [1.0, 0.0, 0.0],
                        [0.0, 1.0, 0.0],
                        [0.3, 0.3, 0.9],
                    ],
                    vec![
                        [0.0, 0.0, -0.0],
                        [1.0, 0.1, 0.0],
                        [0.0, 1.0, 5e-324],
                        [0.3, 0.2, 0.8],
                    ],
                ],
            },
        }
    }

    /// A store of format 1 (before the history was saved), as that version wrote it.
    fn encode_v1(s: &SavedSession) -> Vec<u8> {
        let header = json!({
            "mesh": s.mesh_name,
            "vertices": s.rest_pos.len(),
            "triangles": s.triangles.len(),
            "scene": s.scene_json,
        })
        .to_string();
        let mut payload = Vec::new();
        payload.extend_from_slice(&(header.len() as u32).to_le_bytes());
        payload.extend_from_slice(header.as_bytes());
        for c in s.rest_pos.iter().chain(&s.cur_pos).flatten() {
            payload.extend_from_slice(&c.to_le_bytes());
        }
        for i in s.triangles.iter().flatten() {
            payload.extend_from_slice(&i.to_le_bytes());
        }
        let mut out = MAGIC.to_vec();
        out.extend_from_slice(&1u32.to_le_bytes());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&checksum(&payload).to_le_bytes());
        out.extend_from_slice(&payload);
        out
    }

    #[test]
    fn a_format_1_store_still_reads_with_an_empty_history() {
        let s = sample();
        let back = decode(&encode_v1(&s)).expect("format 1 decodes");
        assert_eq!(back.history, SavedHistory::default());
        assert_eq!((back.cur_pos, back.scene_json), (s.cur_pos, s.scene_json));
    }

    #[test]
    fn a_step_that_names_a_missing_shape_is_refused() {
        let mut s = sample();
        s.history.redo[0].shape = Some(2);
        assert!(
            decode(&encode(&s.view()))
                .unwrap_err()
                .contains("names shape")
        );
        let mut s = sample();
        s.history.shapes[1][2][0] = f64::INFINITY;
        assert!(
            decode(&encode(&s.view()))
                .unwrap_err()
                .contains("not finite")
        );
    }

    #[test]
    fn a_session_round_trips_bit_for_bit() {
        let s = sample();
        let back = decode(&encode(&s.view())).expect("decodes");
        assert_eq!(back, s);
        let bits = |p: &[[f64; 3]]| p.iter().flatten().map(|c| c.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&back.cur_pos),
            bits(&s.cur_pos),
            "-0.0 and subnormals too"
        );
    }

    #[test]
    fn damaged_truncated_and_outdated_stores_are_refused_with_a_reason() {
        let good = encode(&sample().view());
        let mut flipped = good.clone();
        let k = flipped.len() - 5;
        flipped[k] ^= 0x10;
        assert!(decode(&flipped).unwrap_err().contains("checksum"));
        assert!(
            decode(&good[..good.len() - 1])
                .unwrap_err()
                .contains("truncated")
        );
        let mut old = good.clone();
        old[8] = 0;
        assert!(decode(&old).unwrap_err().contains("another version"));
        assert!(decode(b"{\"not\":1}").unwrap_err().contains("not a Cactus"));
        assert!(decode(&[]).is_err());
    }

    #[test]
    fn inconsistent_contents_are_refused_even_with_a_good_checksum() {
        let mut s = sample();
        s.triangles.push([0, 1, 9]);
        assert!(
            decode(&encode(&s.view()))
                .unwrap_err()
                .contains("past the 4 vertices")
        );
        let mut s = sample();
        s.cur_pos[2][1] = f64::NAN;
        assert!(
            decode(&encode(&s.view()))
                .unwrap_err()
                .contains("not finite")
        );
        let mut s = sample();
        s.cur_pos.pop();
        assert!(
            decode(&encode(&s.view())).is_err(),
            "shapes of different lengths"
        );
    }

    /// Deterministic mutations (bit flips, truncations, insertions, overwritten lengths,
    /// each with the checksum fixed up half the time): every one decodes or fails, never
    /// panics.
    #[test]
    fn fuzzed_stores_never_panic() {
        let good = encode(&sample().view());
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut decoded = 0;
        for _ in 0..20_000 {
            let mut b = good.clone();
            for _ in 0..1 + next() % 4 {
                if b.is_empty() {
                    break;
                }
                let at = (next() as usize) % b.len();
                match next() % 5 {
                    0 => b[at] ^= 1 << (next() % 8),
                    1 => b.truncate(at),
                    2 => b.insert(at, next() as u8),
                    3 if b.len() >= PREFIX + 4 => {
                        // A huge header length or count.
                        let v = (next() as u32).to_le_bytes();
                        b[PREFIX..PREFIX + 4].copy_from_slice(&v);
                    }
                    _ => b[at] = next() as u8,
                }
            }
            if next() % 2 == 0 && b.len() >= PREFIX {
                let payload_len = (b.len() - PREFIX) as u64;
                b[12..20].copy_from_slice(&payload_len.to_le_bytes());
                let sum = checksum(&b[PREFIX..]);
                b[20..28].copy_from_slice(&sum.to_le_bytes());
            }
            if decode(&b).is_ok() {
                decoded += 1;
            }
        }
        // Most mutations are caught; a few (a changed coordinate with its checksum
        // fixed up) are valid stores.
        assert!(decoded < 20_000);
    }
}
