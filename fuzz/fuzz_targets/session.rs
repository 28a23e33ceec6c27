//! The saved session's decoder (`cactus_editor::session_store::decode`), then the
//! editor's restore of what it decoded (`Editor::restore_session`, what Restore does).
//!
//! Input: a control byte, then the store. With bit 0 set the rest is a payload, and the
//! target puts the real prefix (magic, version, length, checksum) in front of it, so
//! mutations get past the checksum and reach the header and the arrays; otherwise the
//! rest is the store as is (magic, version, length and checksum checks).
//!
//! Invariants: an error is one non-empty line; a decoded session has as many current
//! as rest positions, at least one triangle, every index in range and every
//! coordinate finite; it encodes to a store that decodes to it bit for bit; the
//! editor restores it with those positions, bit for bit, or refuses it with a message
//! (a scene that does not fit) and keeps its mesh.
#![no_main]

use std::cell::RefCell;

use cactus_editor::backend::BackendInfo;
use cactus_editor::editor::Editor;
use cactus_editor::session_store::{self, SavedHistory, SavedSession, SavedStep, VERSION};
use libfuzzer_sys::fuzz_target;

include!("seeds.rs");

/// Stores written by the real encoder: raw (control byte 0) and as payloads (1).
fn seeds() -> Vec<(String, Vec<u8>)> {
    let tet = SavedSession {
        mesh_name: "tet.off".into(),
        rest_pos: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        cur_pos: vec![[0.1, -0.0, 1e-300], [1.0, 0.2, 0.0], [0.0, 1.0, f64::MIN_POSITIVE], [0.3, 0.1, 0.7]],
        triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        scene_json: r#"{"static":[0,1],"handles":[{"vertices":[3],"translation":[0,0.5,0],"rotation":{"axis":[0,0,1],"degrees":30}}]}"#.into(),
        history: SavedHistory {
            undo: vec![SavedStep { scene_json: r#"{"static":[0,1]}"#.into(), active_handle: None, shape: Some(0) }],
            redo: vec![SavedStep {
                scene_json: r#"{"static":[0],"handles":[{"vertices":[3]}]}"#.into(),
                active_handle: Some(0),
                shape: None,
            }],
            shapes: vec![vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]],
        },
    };
    let open = SavedSession {
        mesh_name: "strip".into(),
        rest_pos: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.5, 2.0, 0.0],
        ],
        cur_pos: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.5, 2.0, 0.0],
        ],
        triangles: vec![[0, 1, 2], [1, 3, 2], [2, 3, 4]],
        scene_json: "{}".into(),
        history: SavedHistory::default(),
    };
    let mut out = Vec::new();
    for (name, s) in [("tet", &tet), ("strip", &open)] {
        let store = session_store::encode(&s.view());
        let mut raw = vec![0u8];
        raw.extend(&store);
        out.push((format!("{name}_store"), raw));
        let mut payload = vec![1u8];
        payload.extend(&store[28..]);
        out.push((format!("{name}_payload"), payload));
    }
    out
}

thread_local! {
    static EDITOR: RefCell<Editor> = RefCell::new({
        let backend = BackendInfo { name: "none".into(), adapter: "fuzz".into() };
        Editor::new(egui::Context::default(), backend)
    });
}

/// FNV-1a 64, as the store's checksum.
fn checksum(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn bits(p: &[[f64; 3]]) -> Vec<u64> {
    p.iter().flatten().map(|c| c.to_bits()).collect()
}

fn same(a: &SavedSession, b: &SavedSession) -> bool {
    a.mesh_name == b.mesh_name
        && a.scene_json == b.scene_json
        && a.triangles == b.triangles
        && bits(&a.rest_pos) == bits(&b.rest_pos)
        && bits(&a.cur_pos) == bits(&b.cur_pos)
        && a.history.undo == b.history.undo
        && a.history.redo == b.history.redo
        && a.history
            .shapes
            .iter()
            .map(|s| bits(s))
            .eq(b.history.shapes.iter().map(|s| bits(s)))
}

fuzz_target!(init: write_seeds_if_asked(seeds), |data: &[u8]| {
    let Some((&ctl, rest)) = data.split_first() else {
        return;
    };
    let store = if ctl & 1 == 1 {
        let mut s = b"CACTUSSN".to_vec();
        s.extend(VERSION.to_le_bytes());
        s.extend((rest.len() as u64).to_le_bytes());
        s.extend(checksum(rest).to_le_bytes());
        s.extend(rest);
        s
    } else {
        rest.to_vec()
    };
    let saved = match session_store::decode(&store) {
        Ok(s) => s,
        Err(msg) => {
            assert!(!msg.is_empty() && !msg.contains('\n'), "bad message {msg:?}");
            return;
        }
    };
    let n = saved.rest_pos.len();
    assert!(n > 0 && !saved.triangles.is_empty());
    assert_eq!(saved.cur_pos.len(), n);
    assert!(saved.triangles.iter().flatten().all(|&i| (i as usize) < n));
    assert!(saved.rest_pos.iter().chain(&saved.cur_pos).flatten().all(|c| c.is_finite()));
    let again = session_store::decode(&session_store::encode(&saved.view()))
        .unwrap_or_else(|e| panic!("our own store does not decode: {e}"));
    assert!(same(&again, &saved), "the round trip changed the session");

    EDITOR.with(|cell| {
        let mut e = cell.borrow_mut();
        let before = e.doc().map(|d| (d.name.clone(), bits(&d.cur_pos)));
        match e.restore_session(saved.clone()) {
            Ok(()) => {
                let doc = e.doc().expect("a restored mesh");
                assert_eq!(doc.name, saved.mesh_name);
                assert_eq!(bits(&doc.rest_pos), bits(&saved.rest_pos));
                assert_eq!(bits(&doc.cur_pos), bits(&saved.cur_pos), "restored bit for bit");
                assert!(e.session().constraints().is_normalized());
            }
            Err(msg) => {
                assert!(!msg.is_empty() && !msg.contains('\n'), "bad message {msg:?}");
                let after = e.doc().map(|d| (d.name.clone(), bits(&d.cur_pos)));
                assert_eq!(before, after, "a refused restore changed the mesh");
            }
        }
    });
});
