//! The session survives a closed window (issue 18, item 3): the editor saves it once the
//! work settles, and a new editor offers it back and restores the shape bit for bit; a
//! damaged store is discarded with a message. egui_kittest on wgpu / lavapipe, with an
//! in-memory store standing in for the native app's file.

use std::cell::RefCell;
use std::rc::Rc;

mod common;

use cactus_arap::RigidTransform;
use cactus_editor::session_restore::SessionStore;
use common::{H, with};
use egui_kittest::kittest::Queryable;

#[derive(Clone, Default)]
struct MemoryStore(Rc<RefCell<Option<Vec<u8>>>>);

impl SessionStore for MemoryStore {
    fn load(&self) -> Option<Result<Vec<u8>, String>> {
        self.0.borrow().clone().map(Ok)
    }
    fn save(&self, bytes: Vec<u8>) {
        *self.0.borrow_mut() = Some(bytes);
    }
    fn clear(&self) {
        *self.0.borrow_mut() = None;
    }
}

fn editor_with(store: &MemoryStore) -> H {
    let mut h = common::build(900.0, 650.0);
    let store = store.clone();
    with(&h, move |e| e.set_session_store(Box::new(store)));
    h.run_steps(2);
    h
}

/// Steps frames until the solver is idle and the autosave had time to run.
fn settle_and_save(h: &mut H, store: &MemoryStore) {
    let started = std::time::Instant::now();
    while started.elapsed().as_secs() < 30 {
        h.step();
        let idle = with(h, |e| common::is_settled(e));
        if idle && store.0.borrow().is_some() {
            // One more quiet second would save a newer shape; check it is current.
            let (saved, now) = with(h, |e| {
                (
                    cactus_editor::session_store::decode(store.0.borrow().as_ref().expect("saved"))
                        .expect("decodes")
                        .cur_pos,
                    e.doc().expect("mesh").cur_pos.clone(),
                )
            });
            if saved == now {
                return;
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    panic!("no save of the settled shape within 30 s");
}

#[test]
fn an_edited_session_comes_back_exactly_in_a_new_editor() {
    let store = MemoryStore::default();
    let mut h = editor_with(&store);
    // An untouched demo is no work: nothing is saved.
    h.run_steps(5);
    std::thread::sleep(std::time::Duration::from_millis(1200));
    h.run_steps(5);
    assert!(store.0.borrow().is_none(), "an untouched demo is not saved");
    // Edit: move the handle (one undo step), let it settle and save.
    with(&h, |e| {
        e.load_demo("bar").expect("bar");
        e.record_undo();
        e.move_handle(
            0,
            RigidTransform {
                rotation: RigidTransform::rotation_from_axis_degrees([0.0, 0.0, 1.0], 30.0)
                    .expect("axis"),
                translation: [0.6, -0.2, 0.1],
                pivot: None,
            },
        );
    });
    settle_and_save(&mut h, &store);
    let (pos, scene) = with(&h, |e| (e.doc().expect("mesh").cur_pos.clone(), e.scene()));

    // A new editor (the next start) asks; Restore brings it all back.
    let mut again = editor_with(&store);
    again.get_by_label("Restore the last session?");
    again.get_by_label("Restore").click();
    again.run_steps(3);
    with(&again, |e| {
        let doc = e.doc().expect("mesh");
        assert_eq!(doc.name, "bar");
        let bits = |p: &[[f64; 3]]| p.iter().flatten().map(|c| c.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&doc.cur_pos), bits(&pos), "the shape, bit for bit");
        assert_eq!(e.scene(), scene);
    });
    // The solver holds the restored shape.
    again.run_steps(20);
    let held = with(&again, |e| e.doc().expect("mesh").cur_pos.clone());
    assert_eq!(held, pos);

    // Start clean forgets it.
    let mut third = editor_with(&store);
    third.get_by_label("Start clean").click();
    third.run_steps(2);
    assert!(store.0.borrow().is_none());
}

#[test]
fn a_damaged_store_gives_a_clean_start_and_a_message() {
    for damage in [0usize, 1, 2] {
        let store = MemoryStore::default();
        {
            let mut h = editor_with(&store);
            with(&h, |e| {
                e.record_undo();
                {
                    let mut t = e.session().constraints().handles[0].transform;
                    t.translation = [0.0, 0.1, 0.0];
                    e.move_handle(0, t);
                }
            });
            settle_and_save(&mut h, &store);
        }
        {
            let mut bytes = store.0.borrow_mut();
            let b = bytes.as_mut().expect("saved");
            match damage {
                0 => {
                    let k = b.len() / 2;
                    b[k] ^= 0x40;
                }
                1 => b.truncate(b.len() - 7),
                _ => b[8] = 99, // an unknown format version
            }
        }
        let h = editor_with(&store);
        with(&h, |e| {
            assert!(
                e.messages()
                    .iter()
                    .any(|(_, m)| m.starts_with("The saved session was discarded")),
                "damage {damage}: a message"
            );
            assert_eq!(e.doc().expect("mesh").name, "cactus", "a clean start");
        });
        assert!(
            store.0.borrow().is_none(),
            "damage {damage}: the store is discarded"
        );
        assert!(h.query_by_label("Restore the last session?").is_none());
    }
}

/// The undo history comes back with the session: after a restore, undo returns each
/// earlier shape bit for bit, and redo the later ones.
#[test]
fn the_undo_history_comes_back_with_the_session() {
    let store = MemoryStore::default();
    let mut h = editor_with(&store);
    with(&h, |e| e.load_demo("bar").expect("bar"));
    common::settle(&mut h);
    let bits = |p: &[[f64; 3]]| p.iter().flatten().map(|c| c.to_bits()).collect::<Vec<_>>();
    let mut shapes = vec![with(&h, |e| bits(&e.doc().expect("mesh").cur_pos))];
    for (deg, x) in [(20.0, 0.3), (-35.0, 0.5)] {
        with(&h, |e| {
            e.record_undo();
            e.move_handle(
                0,
                RigidTransform {
                    rotation: RigidTransform::rotation_from_axis_degrees([0.0, 0.0, 1.0], deg)
                        .expect("axis"),
                    translation: [x, 0.1, 0.0],
                    pivot: None,
                },
            );
        });
        settle_and_save(&mut h, &store);
        shapes.push(with(&h, |e| bits(&e.doc().expect("mesh").cur_pos)));
    }
    // One step undone before the window closes: the saved history has a redo step too.
    with(&h, |e| assert!(e.undo()));
    settle_and_save(&mut h, &store);
    assert_eq!(
        with(&h, |e| bits(&e.doc().expect("mesh").cur_pos)),
        shapes[1]
    );

    let mut again = editor_with(&store);
    again.get_by_label("Restore").click();
    again.run_steps(3);
    with(&again, |e| {
        assert_eq!(bits(&e.doc().expect("mesh").cur_pos), shapes[1]);
        assert_eq!(
            (e.undo_stack().undo_len(), e.undo_stack().redo_len()),
            (1, 1)
        );
        assert!(e.undo());
    });
    again.run_steps(3);
    with(&again, |e| {
        assert_eq!(bits(&e.doc().expect("mesh").cur_pos), shapes[0], "undo");
        assert!(e.redo());
    });
    again.run_steps(3);
    with(&again, |e| {
        assert!(e.redo());
    });
    again.run_steps(3);
    with(&again, |e| {
        assert_eq!(
            bits(&e.doc().expect("mesh").cur_pos),
            shapes[2],
            "redo twice"
        );
    });
}
