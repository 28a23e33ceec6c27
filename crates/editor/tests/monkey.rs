//! A monkey test of the editor (issue 18, item 5): seeded random sequences of user
//! actions, through egui_kittest (wgpu / lavapipe), with the editor's invariants checked
//! after every step.
//!
//! The actions are real input where that is practical: key presses (tools, gizmo kind,
//! view keys, arrow nudges, undo / redo, Esc), pointer drags and clicks on the viewport
//! (paint anchors, handles, erase, box select with Alt or the Box select button, orbit,
//! wheel zoom) and on the gizmo (arrows, the view-plane centre, rotation rings, Esc in
//! the middle of a drag), clicks on the side panel's buttons and the energy menu, and
//! files dropped on the window (valid and broken SCENE.json, valid meshes and garbage,
//! truncated files, NaN coordinates, bad indices). The editor's public methods stand in
//! where the UI path is a native dialog or a long slider drag: demos, solver settings
//! (energy, weights, smoothness, method, limits).
//!
//! After every step: no panic; the constraint lists are sorted, unique, within the
//! vertex count and give each vertex one role; the active handle exists; every position
//! is finite and the f32 copy the renderer and picking use is current; once the solver
//! has settled, handle vertices sit exactly (bitwise, as `interaction.rs` asserts) where
//! their transforms put them and static anchors at rest; Messages, the energy history
//! and the undo history stay within their bounds. Round trips of undo then redo give
//! back the same positions and constraints bit for bit, a restored shape is held, an Esc
//! in a gizmo drag restores the pose from before it, and a file that fails to load
//! leaves everything as it was with an error in Messages.
//!
//! The solver runs on the UI thread a fixed number of iterations per frame (the inline
//! engine's time budget would make a run depend on the machine's speed), so a seed
//! replays exactly. `CACTUS_MONKEY_SEEDS=N` runs seeds 0..N (default 200),
//! `CACTUS_MONKEY_STEPS=S` actions per seed (default [`DEFAULT_STEPS`]),
//! `CACTUS_MONKEY_SEED=k` only seed k (a failure prints the command), and
//! `CACTUS_MONKEY_VERBOSE=1` prints every action as it runs.

mod common;

use std::cell::RefCell;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use cactus_arap::{
    ConstraintSet, EnergyKind, Init, Method, Rotation, Scene, SceneHandle, SceneSolver, StopKind,
    WeightKind,
};
use cactus_editor::Editor;
use cactus_editor::editor::Level;
use cactus_editor::engine::SolveEngine;
use cactus_editor::gizmo::GizmoKind;
use cactus_editor::selection::Tool;
use cactus_live::{Command, Event, LiveSolver};
use common::{CTRL, H, Rng, frame, key, pos, same_bits, tap, with};
use egui::{Key, Modifiers, PointerButton, Pos2};
use egui_kittest::kittest::Queryable;

/// Seeds in a default run (CI).
const DEFAULT_SEEDS: u64 = 200;
/// Actions per seed in a default run: 200 seeds × 300 actions are about 240,000 frames,
/// about 95 s on this project's 2-core machine (measured: 200 × 100 in 32 s).
const DEFAULT_STEPS: usize = 300;
/// The seeds are split over this many tests, which the test harness runs in parallel.
const SHARDS: u64 = 4;
/// Frames a Settle action waits for the solver at most.
const SETTLE_FRAMES: usize = 40;

#[test]
fn monkey_shard_0() {
    run_shard(0);
}

#[test]
fn monkey_shard_1() {
    run_shard(1);
}

#[test]
fn monkey_shard_2() {
    run_shard(2);
}

#[test]
fn monkey_shard_3() {
    run_shard(3);
}

fn env_number(name: &str) -> Option<u64> {
    let text = std::env::var(name).ok()?;
    match text.trim().parse() {
        Ok(n) => Some(n),
        Err(_) => panic!("{name}={text:?} is not a number"),
    }
}

fn run_shard(shard: u64) {
    let steps = env_number("CACTUS_MONKEY_STEPS").map_or(DEFAULT_STEPS, |s| s as usize);
    let seeds: Vec<u64> = match env_number("CACTUS_MONKEY_SEED") {
        Some(k) => vec![k],
        None => (0..env_number("CACTUS_MONKEY_SEEDS").unwrap_or(DEFAULT_SEEDS)).collect(),
    };
    let verbose = std::env::var_os("CACTUS_MONKEY_VERBOSE").is_some();
    let device = common::shared_device();
    let started = std::time::Instant::now();
    let mut failures = Vec::new();
    let (mut ran, mut frames) = (0, 0);
    for seed in seeds.into_iter().filter(|s| s % SHARDS == shard) {
        ran += 1;
        match run_seed(&device, seed, steps, verbose) {
            Ok(f) => frames += f,
            Err(report) => {
                eprintln!("{report}");
                failures.push(seed);
            }
        }
        if ran % 50 == 0 {
            eprintln!(
                "monkey shard {shard}: {ran} seeds (up to {seed}), {} failed, {:.0} s",
                failures.len(),
                started.elapsed().as_secs_f64()
            );
        }
    }
    eprintln!(
        "monkey shard {shard}: {ran} seeds × {steps} actions, {frames} frames, in {:.1} s",
        started.elapsed().as_secs_f64()
    );
    assert!(
        failures.is_empty(),
        "monkey seeds {failures:?} failed (their actions are printed above)"
    );
}

/// Runs one seed: the frames it ran, or on a failure or a panic the report: seed, step,
/// what failed, the command that replays it and the actions so far.
fn run_seed(
    device: &egui_wgpu::RenderState,
    seed: u64,
    steps: usize,
    verbose: bool,
) -> Result<u64, String> {
    let log = RefCell::new(Log::default());
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let mut monkey = Monkey::new(device, seed, &log, verbose);
        monkey.run(steps)?;
        Ok(with(&monkey.h, |e| e.stats().ui_frames))
    }));
    let failure = match outcome {
        Ok(Ok(frames)) => return Ok(frames),
        Ok(Err(failure)) => failure,
        Err(panic) => {
            let text = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "a panic".into());
            format!("panic: {text}")
        }
    };
    let log = log.into_inner();
    Err(format!(
        "monkey seed {seed} failed at step {}: {failure}\n\
         replay: CACTUS_MONKEY_SEED={seed} CACTUS_MONKEY_STEPS={steps} \
         cargo test --workspace --test monkey\nactions:\n{}",
        log.step,
        log.lines.join("\n")
    ))
}

/// What a seed did so far: the step running and a line per action.
#[derive(Default)]
struct Log {
    step: usize,
    lines: Vec<String>,
}

// ---- The solver, a fixed number of iterations per frame ----

/// The live solver on the UI thread, `per_frame` iterations per frame.
struct CountedEngine {
    live: LiveSolver,
    events: Vec<Event>,
    per_frame: usize,
}

impl SolveEngine for CountedEngine {
    fn send(&mut self, command: Command) {
        if let Some(event) = self.live.handle(command) {
            self.events.push(event);
        }
    }

    fn poll(&mut self, budget_ms: Option<f64>) -> Vec<Event> {
        if budget_ms.is_some() {
            for _ in 0..self.per_frame {
                // A budget of 0 ms runs exactly one iteration.
                match self.live.pump(0.0) {
                    Some(event) => self.events.push(event),
                    None => break,
                }
            }
        }
        std::mem::take(&mut self.events)
    }

    fn is_inline(&self) -> bool {
        true
    }

    fn name(&self) -> &'static str {
        "inline"
    }
}

// ---- Files ----

/// A file dropped on the window.
#[derive(Debug)]
struct DroppedBytes {
    path: PathBuf,
    bytes: Vec<u8>,
}

impl egui::DroppedFile for DroppedBytes {
    fn path(&self) -> &Path {
        &self.path
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        Ok(self.bytes.clone())
    }
}

/// What a dropped file should do.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Expect {
    Load,
    Fail,
    /// Either (a truncated file may still be a valid, smaller one; odd solver settings).
    Either,
}

/// Small meshes written by the project's own writers.
fn mesh_file(rng: &mut Rng) -> (String, Vec<u8>, Option<usize>) {
    use cactus_mesh::Format;
    let ico = |levels| cactus_mesh::demo::icosphere(levels);
    let (name, format, mesh) = match rng.below(5) {
        0 => ("ico2.off", Format::Off, ico(2)),
        1 => ("ico1.obj", Format::Obj, ico(1)),
        2 => {
            let mut egg = ico(2);
            for p in &mut egg.positions {
                p[1] *= 2.5;
            }
            ("egg.ply", Format::Ply, egg)
        }
        3 => {
            // Two components: one of them may get no anchor.
            let a = ico(1);
            let mut b = ico(1);
            let n = a.positions.len() as u32;
            for p in &mut b.positions {
                p[0] += 3.0;
            }
            let mut mesh = a;
            mesh.positions.extend(b.positions);
            mesh.triangles
                .extend(b.triangles.iter().map(|t| t.map(|v| v + n)));
            ("two.obj", Format::Obj, mesh)
        }
        _ => {
            // ASCII STL (the project writes no STL: it cannot keep vertex identity).
            let mesh = ico(1);
            let mut text = String::from("solid ico\n");
            for t in &mesh.triangles {
                text.push_str("facet normal 0 0 0\nouter loop\n");
                for &v in t {
                    let [x, y, z] = mesh.positions[v as usize];
                    text.push_str(&format!("vertex {x} {y} {z}\n"));
                }
                text.push_str("endloop\nendfacet\n");
            }
            text.push_str("endsolid ico\n");
            // The loader merges the corners back into shared vertices.
            return ("ico1.stl".into(), text.into_bytes(), None);
        }
    };
    let bytes = cactus_mesh::write(format, &mesh.positions, &mesh.triangles)
        .expect("the writers write a small mesh");
    (name.to_string(), bytes, Some(mesh.positions.len()))
}

/// A broken mesh file and whether it must fail to load.
fn broken_mesh_file(rng: &mut Rng) -> (String, Vec<u8>, Expect, &'static str) {
    let off = "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    match rng.below(6) {
        0 => {
            let len = rng.below(300) as usize;
            let bytes = (0..len).map(|_| rng.next() as u8).collect();
            let names = [
                "junk.off", "junk.obj", "junk.ply", "junk.stl", "junk.gz", "junk",
            ];
            let name = names[rng.below(names.len() as u64) as usize];
            (name.into(), bytes, Expect::Either, "garbage")
        }
        1 => {
            let (name, mut bytes, _) = mesh_file(rng);
            let cut = rng.below(bytes.len() as u64) as usize;
            bytes.truncate(cut);
            (format!("cut-{name}"), bytes, Expect::Either, "truncated")
        }
        2 => {
            let bad = ["nan", "NaN", "inf", "-inf", "1e999"];
            let word = bad[rng.below(bad.len() as u64) as usize];
            let text = off.replacen("1 0 0", &format!("1 {word} 0"), 1);
            (
                "nan.off".into(),
                text.into_bytes(),
                Expect::Fail,
                "non-finite OFF",
            )
        }
        3 => {
            let text = "v 0 0 0\nv 1 0 0\nv nan 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
            ("nan.obj".into(), text.into(), Expect::Fail, "NaN OBJ")
        }
        4 => {
            let text = off.replacen("3 1 2 3", "3 1 2 99", 1);
            (
                "index.off".into(),
                text.into_bytes(),
                Expect::Fail,
                "bad index",
            )
        }
        _ => ("empty.obj".into(), Vec::new(), Expect::Fail, "empty"),
    }
}

fn pick<T: Copy>(rng: &mut Rng, items: &[T]) -> T {
    items[rng.below(items.len() as u64) as usize]
}

/// Some vertices of `0..n`: a run or scattered (unsorted, with repeats: the editor
/// normalises them), none of `avoid`.
fn some_vertices(rng: &mut Rng, n: usize, avoid: &[u32]) -> Vec<u32> {
    let n = n.max(1) as u64;
    let mut out: Vec<u32> = if rng.below(2) == 0 {
        let len = 1 + rng.below((n / 5).max(1));
        let start = rng.below(n);
        (start..(start + len).min(n)).map(|v| v as u32).collect()
    } else {
        (0..1 + rng.below(12))
            .map(|_| rng.below(n) as u32)
            .collect()
    };
    out.retain(|v| !avoid.contains(v));
    out
}

/// A random solver block; `odd`: values outside the UI's ranges.
fn solver_block(rng: &mut Rng, odd: bool) -> SceneSolver {
    let mut s = SceneSolver::default();
    if rng.below(3) == 0 {
        s.energy = Some(pick(
            rng,
            &[
                EnergyKind::Spokes,
                EnergyKind::SpokesAndRims,
                EnergyKind::SmoothRotations,
            ],
        ));
    }
    if rng.below(3) == 0 {
        s.weights = Some(pick(
            rng,
            &[
                WeightKind::Cotan,
                WeightKind::CotanClamped,
                WeightKind::CotanAngleClamped,
                WeightKind::Uniform,
            ],
        ));
    }
    if rng.below(4) == 0 {
        s.method = Some(pick(
            rng,
            &[Method::Anderson, Method::Multilevel, Method::LocalGlobal],
        ));
    }
    if rng.below(4) == 0 {
        s.init = Some(pick(rng, &[Init::Rest, Init::Laplacian]));
    }
    if rng.below(4) == 0 {
        s.stop = Some(pick(rng, &[StopKind::Gradient, StopKind::EnergyChange]));
    }
    if odd {
        match rng.below(5) {
            0 => s.history = Some(pick(rng, &[0, 17, 1000])),
            1 => s.tolerance = Some(pick(rng, &[-1.0, 0.0, 1e300])),
            2 => s.smoothness = Some(pick(rng, &[-1.0, 1e9, 1e300])),
            3 => s.max_iterations = Some(0),
            _ => s.max_iterations = Some(usize::MAX),
        }
    } else {
        if rng.below(4) == 0 {
            s.smoothness = Some(pick(rng, &[0.0, 1e-4, 0.02, 0.5, 1.0]));
        }
        if rng.below(5) == 0 {
            s.max_iterations = Some(pick(rng, &[1, 3, 50, 10_000]));
        }
        if rng.below(5) == 0 {
            s.tolerance = Some(pick(rng, &[1e-6, 1e-3, 1e-2]));
        }
        if rng.below(6) == 0 {
            s.history = Some(pick(rng, &[1, 3, 16]));
        }
    }
    s
}

/// A valid scene for a mesh of `n` vertices and size `diag`.
fn valid_scene(rng: &mut Rng, n: usize, diag: f64) -> Scene {
    let mut taken: Vec<u32> = Vec::new();
    let static_vertices = if rng.below(5) == 0 {
        Vec::new()
    } else {
        some_vertices(rng, n, &[])
    };
    taken.extend(&static_vertices);
    let mut handles = Vec::new();
    for _ in 0..rng.below(3) {
        let vertices = some_vertices(rng, n, &taken);
        if vertices.is_empty() {
            continue;
        }
        taken.extend(&vertices);
        let d = 0.3 * diag;
        let rotation = match rng.below(3) {
            0 => None,
            1 => Some(Rotation {
                axis: Some([rng.signed(), rng.signed(), 1.0]),
                degrees: Some(90.0 * rng.signed()),
                quaternion: None,
            }),
            _ => Some(Rotation {
                axis: None,
                degrees: None,
                quaternion: Some([1.0, rng.signed(), rng.signed(), rng.signed()]),
            }),
        };
        handles.push(SceneHandle {
            vertices,
            translation: [d * rng.signed(), d * rng.signed(), d * rng.signed()],
            rotation,
            pivot: (rng.below(4) == 0).then(|| [rng.signed(), rng.signed(), rng.signed()]),
        });
    }
    Scene {
        static_vertices,
        handles,
        solver: solver_block(rng, false),
    }
}

/// A broken or odd SCENE.json for a mesh of `n` vertices.
fn broken_scene(rng: &mut Rng, n: usize, diag: f64) -> (Vec<u8>, Expect, &'static str) {
    let scene = valid_scene(rng, n, diag);
    let json = scene.to_json_pretty();
    match rng.below(8) {
        0 => {
            let cut = rng.below(json.len() as u64) as usize;
            (json[..cut].into(), Expect::Fail, "truncated")
        }
        1 => (
            br#"{"static": [0], "handles": [{"vertices": [4000000000]}]}"#.to_vec(),
            Expect::Fail,
            "index out of range",
        ),
        2 => (
            br#"{"statik": [0]}"#.to_vec(),
            Expect::Fail,
            "unknown field",
        ),
        3 => (
            br#"{"static": [1, 2], "handles": [{"vertices": [2, 3]}]}"#.to_vec(),
            Expect::Fail,
            "a vertex both static and in a handle",
        ),
        4 => (
            br#"{"static": [0], "handles": [{"vertices": [1], "rotation": {"axis": [0, 0, 0], "degrees": 30}}]}"#
                .to_vec(),
            Expect::Fail,
            "zero rotation axis",
        ),
        5 => (vec![b'{', 0xff, 0xfe, b'}'], Expect::Fail, "not UTF-8"),
        6 => {
            let mut odd = scene;
            odd.solver = solver_block(rng, true);
            (odd.to_json_pretty().into(), Expect::Either, "odd solver settings")
        }
        _ => {
            // Far but finite poses and pivots.
            let mut far = scene;
            for h in &mut far.handles {
                h.translation = [1e150, -1e150, 1e150];
                h.pivot = Some([1e150, 0.0, -1e150]);
            }
            (far.to_json_pretty().into(), Expect::Either, "far handles")
        }
    }
}

// ---- State snapshots ----

/// Everything of the constraints, bit for bit.
type ConstraintBits = (Vec<u32>, Vec<(Vec<u32>, Vec<u64>, Option<[u64; 3]>)>);

fn constraint_bits(c: &ConstraintSet) -> ConstraintBits {
    (
        c.static_vertices.clone(),
        c.handles
            .iter()
            .map(|h| {
                let t = &h.transform;
                let mut bits: Vec<u64> = t.rotation.iter().flatten().map(|x| x.to_bits()).collect();
                bits.extend(t.translation.map(f64::to_bits));
                (
                    h.vertices.clone(),
                    bits,
                    t.pivot.map(|p| p.map(f64::to_bits)),
                )
            })
            .collect(),
    )
}

/// The undoable state: positions and constraints, bit for bit, and the active handle.
#[derive(Clone, PartialEq)]
struct Snapshot {
    positions: Vec<[u64; 3]>,
    constraints: ConstraintBits,
    active: Option<usize>,
}

fn snapshot(e: &Editor) -> Snapshot {
    Snapshot {
        positions: e
            .doc()
            .map(|d| d.cur_pos.iter().map(|p| p.map(f64::to_bits)).collect())
            .unwrap_or_default(),
        constraints: constraint_bits(e.session().constraints()),
        active: e.session().active_handle(),
    }
}

/// What a failed load must leave as it was: the mesh, the edits, the settings, and the
/// shape if the solver had settled (else it solves on).
#[derive(Clone, PartialEq)]
struct LoadState {
    mesh_id: Option<u64>,
    constraints: ConstraintBits,
    active: Option<usize>,
    positions: Option<Vec<[u64; 3]>>,
    options: String,
    undo: (usize, usize),
}

fn load_state(e: &Editor, settled: bool) -> LoadState {
    let s = snapshot(e);
    LoadState {
        mesh_id: e.doc().map(|d| d.mesh_id()),
        constraints: s.constraints,
        active: s.active,
        positions: settled.then_some(s.positions),
        options: format!("{:?}", e.session().options()),
        undo: (e.undo_stack().undo_len(), e.undo_stack().redo_len()),
    }
}

/// Lines ever added to Messages (the log drops old ones) and the latest.
fn message_count(e: &Editor) -> usize {
    e.messages().len() + e.messages().dropped()
}

fn last_message(e: &Editor) -> Option<(Level, String)> {
    e.messages().iter().next_back().cloned()
}

// ---- Invariants ----

/// The invariants that hold after every step; the first one broken, if any.
fn check_invariants(e: &mut Editor) -> Result<(), String> {
    let n = e.vertex_count();
    let c = e.session().constraints();
    let sorted = |v: &[u32]| v.windows(2).all(|w| w[0] < w[1]);
    if !sorted(&c.static_vertices) || !c.handles.iter().all(|h| sorted(&h.vertices)) {
        return Err(format!("constraint lists not sorted and unique: {c:?}"));
    }
    let out_of_range = c
        .static_vertices
        .iter()
        .chain(c.handles.iter().flat_map(|h| &h.vertices))
        .find(|&&v| v as usize >= n);
    if let Some(v) = out_of_range {
        return Err(format!("vertex {v} constrained, but the mesh has {n}"));
    }
    if !c.is_empty()
        && let Err(err) = c.roles(n)
    {
        return Err(format!("the constraints conflict: {err}"));
    }
    if let Some(a) = e.session().active_handle()
        && a >= c.handles.len()
    {
        return Err(format!("active handle {a} of {} handles", c.handles.len()));
    }
    let Some(doc) = e.doc() else {
        return Err("no mesh".into());
    };
    if doc.rest_pos.len() != n || doc.cur_pos.len() != n {
        return Err("the shapes differ in length".into());
    }
    if let Some(t) = doc
        .triangles
        .iter()
        .find(|t| t.iter().any(|&v| v as usize >= n))
    {
        return Err(format!("triangle {t:?} of a mesh of {n} vertices"));
    }
    for (name, shape) in [("current", &doc.cur_pos), ("rest", &doc.rest_pos)] {
        if let Some(v) = shape.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
            return Err(format!("{name} position {v} is {:?}", shape[v]));
        }
    }
    let f32s = doc.cur_pos_f32();
    if f32s.len() != n
        || doc
            .cur_pos
            .iter()
            .zip(f32s.iter())
            .any(|(p, q)| p.map(|x| (x as f32).to_bits()) != q.map(f32::to_bits))
    {
        return Err("the renderer's copy of the shape is stale".into());
    }
    let s = &e.session().status();
    let settled = !e.session().hold()
        && !e.session().busy()
        && (s.converged || s.capped)
        && !s.preparing
        && !s.failed;
    if settled {
        if let Some(off) = common::handle_off_target(e) {
            return Err(format!("settled ({}), but {off}", s.word()));
        }
        let doc = e.doc().expect("mesh");
        for &v in &e.session().constraints().static_vertices {
            let (at, rest) = (doc.cur_pos[v as usize], doc.rest_pos[v as usize]);
            if at.map(f64::to_bits) != rest.map(f64::to_bits) {
                return Err(format!(
                    "settled ({}), but static vertex {v} is at {at:?}, its rest is {rest:?}",
                    s.word()
                ));
            }
        }
    }
    if e.session().constraints().is_empty() && !e.session().hold() && s.word() != "idle" {
        return Err(format!("no constraints, but the status is {}", s.word()));
    }
    if e.messages().len() > cactus_editor::messages::MAX_LINES {
        return Err(format!("{} lines in Messages", e.messages().len()));
    }
    let history = &e.session().history();
    let points: usize = history.episodes().map(|ep| ep.energy.len()).sum();
    if history.episodes().len() > cactus_editor::energy_history::MAX_EPISODES
        || history.len() > cactus_editor::energy_history::MAX_POINTS
        || points != history.len()
    {
        return Err(format!(
            "energy history of {} edits, {} points (counted {points})",
            history.episodes().len(),
            history.len()
        ));
    }
    if e.undo_stack().undo_len() > cactus_editor::undo::MAX_STEPS
        || (e.undo_stack().undo_len() > 1 && e.undo_stack().bytes() > e.undo_stack().budget_bytes())
    {
        return Err(format!(
            "undo history of {} steps, {} bytes",
            e.undo_stack().undo_len(),
            e.undo_stack().bytes()
        ));
    }
    let cam = &e.view().camera;
    if !(cam.yaw.is_finite() && cam.pitch.is_finite() && cam.distance.is_finite())
        || !cam.pivot_world.is_finite()
    {
        return Err(format!("the camera is not finite: {cam:?}"));
    }
    Ok(())
}

// ---- The monkey ----

struct Monkey<'a> {
    h: H,
    rng: Rng,
    log: &'a RefCell<Log>,
    verbose: bool,
    seed: u64,
    step: usize,
    /// The undo history's byte limit is small: edits drop old steps.
    small_undo: bool,
}

/// The result of an action's own checks.
type Outcome = Result<(), String>;

fn ensure(ok: bool, what: impl FnOnce() -> String) -> Outcome {
    if ok { Ok(()) } else { Err(what()) }
}

impl<'a> Monkey<'a> {
    fn new(
        device: &egui_wgpu::RenderState,
        seed: u64,
        log: &'a RefCell<Log>,
        verbose: bool,
    ) -> Self {
        let mut rng = Rng(seed.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ 0x6d6f_6e6b_6579);
        let per_frame = pick(&mut rng, &[2, 5, 12]);
        // Sometimes an undo history of a few shapes only (the bar's is 40 kB), so that
        // its byte limit drops steps.
        let undo_budget = pick(&mut Rng(seed ^ 0x756e_646f), &[None, None, Some(160_000)]);
        let h = common::build_on(device, 1100.0, 1000.0);
        with(&h, |e| {
            e.set_engine(Box::new(CountedEngine {
                live: LiveSolver::new(),
                events: Vec::new(),
                per_frame,
            }));
            if let Some(bytes) = undo_budget {
                e.reset_undo_with_budget(bytes);
            }
        });
        // No frame yet: the first action loads a small mesh, so the start-up demo is
        // never set up.
        let mut monkey = Self {
            h,
            rng,
            log,
            verbose,
            seed,
            step: 0,
            small_undo: undo_budget.is_some(),
        };
        monkey.note(format!(
            "seed {seed}: {per_frame} solver iterations per frame, undo budget {undo_budget:?} bytes"
        ));
        monkey
    }

    fn note(&mut self, line: String) {
        if self.verbose {
            eprintln!("{line}");
        }
        self.log.borrow_mut().lines.push(line);
    }

    fn run(&mut self, steps: usize) -> Result<(), String> {
        for step in 0..steps {
            self.step = step;
            self.log.borrow_mut().step = step;
            let outcome = if step == 0 {
                // Start from a small mesh, not the start-up demo.
                if self.rng.below(3) == 0 {
                    self.drop_mesh(false)
                } else {
                    self.load_demo("bar")
                }
            } else {
                self.random_action()
            };
            outcome?;
            self.frames_after()?;
            with(&self.h, check_invariants)?;
        }
        // What the seed ends with, to compare replays (CACTUS_MONKEY_VERBOSE).
        let end = with(&self.h, |e| {
            let s = snapshot(e);
            let mut hash = 0xcbf2_9ce4_8422_2325u64;
            for x in s.positions.iter().flatten() {
                hash = (hash ^ x).wrapping_mul(0x0100_0000_01b3);
            }
            format!(
                "seed {} end: {} vertices, shape hash {hash:016x}, {} handles, {} frames",
                self.seed,
                s.positions.len(),
                s.constraints.1.len(),
                e.stats().ui_frames
            )
        });
        self.note(end);
        Ok(())
    }

    /// Idle frames after an action: mostly none, sometimes until the solver settles.
    fn frames_after(&mut self) -> Outcome {
        match self.rng.below(25) {
            0..=15 => Ok(()),
            16..=20 => {
                self.h.step();
                Ok(())
            }
            21..=22 => {
                self.h.run_steps(3);
                Ok(())
            }
            _ => self.settle(),
        }
    }

    fn settle(&mut self) -> Outcome {
        for _ in 0..SETTLE_FRAMES {
            if with(&self.h, |e| common::is_settled(e)) {
                break;
            }
            self.h.step();
        }
        Ok(())
    }

    fn random_action(&mut self) -> Outcome {
        let r = self.rng.below(1000);
        match r {
            0..60 => self.tool_key(),
            60..90 => self.gizmo_kind_key(),
            90..130 => self.view_key(),
            130..190 => self.nudge_key(),
            190..210 => self.brush_key(),
            210..220 => self.escape_key(),
            220..290 => self.undo_key(),
            290..330 => self.redo_key(),
            330..400 => self.undo_redo_round_trip(),
            400..460 => self.click(),
            460..560 => self.stroke(),
            560..590 => self.box_select(),
            590..620 => self.orbit_or_zoom(),
            620..740 => self.gizmo_drag(),
            740..760 => self.button("Reset pose"),
            760..770 => self.button("Re-initialise"),
            770..780 => self.button("Clear"),
            780..790 => self.button("Invert"),
            790..800 => self.suggested_move(),
            800..810 => self.active_handle(),
            810..830 => self.apply_as_rest(),
            830..850 => self.energy_menu(),
            850..880 => self.solver_setting(),
            880..900 => self.drop_scene(true),
            900..920 => self.drop_scene(false),
            920..935 => self.drop_mesh(false),
            935..955 => self.drop_mesh(true),
            955..965 => self.load_demo("bar"),
            965..985 => {
                self.note(format!("{:3} settle", self.step));
                self.settle()
            }
            _ => {
                let frames = 1 + self.rng.below(5) as usize;
                self.note(format!("{:3} wait {frames} frames", self.step));
                self.h.run_steps(frames);
                Ok(())
            }
        }
    }

    // ---- Input helpers ----

    fn view_rect(&self) -> egui::Rect {
        with(&self.h, |e| e.view().rect)
    }

    /// A random point in the view.
    fn view_point(&mut self) -> Pos2 {
        let r = self.view_rect().shrink(4.0);
        let x = r.min.x + (self.rng.signed() as f32 * 0.5 + 0.5) * r.width();
        let y = r.min.y + (self.rng.signed() as f32 * 0.5 + 0.5) * r.height();
        egui::pos2(x, y)
    }

    /// A random visible vertex and its screen point, if one is found in a few tries.
    fn visible_vertex(&mut self) -> Option<(u32, Pos2)> {
        let n = with(&self.h, |e| e.vertex_count()) as u64;
        if n == 0 {
            return None;
        }
        for _ in 0..6 {
            let v = self.rng.below(n) as u32;
            if let Some(p) = with(&self.h, |e| e.project_vertex(v)) {
                return Some((v, pos(p)));
            }
        }
        None
    }

    /// Mostly a visible vertex, sometimes anywhere in the view.
    fn target_point(&mut self) -> Pos2 {
        if self.rng.below(6) != 0
            && let Some((_, p)) = self.visible_vertex()
        {
            return p;
        }
        self.view_point()
    }

    fn modifiers(&mut self) -> Modifiers {
        match self.rng.below(8) {
            0 => Modifiers::SHIFT,
            1 => CTRL,
            _ => Modifiers::NONE,
        }
    }

    /// A press at `path[0]` (the pointer rests there for a frame first), a frame per
    /// later point, then the release at the last; Esc within the move `escape_at`.
    /// Returns whether the press grabbed the gizmo.
    fn pointer_drag(
        &mut self,
        button: PointerButton,
        modifiers: Modifiers,
        path: &[Pos2],
        escape_at: Option<usize>,
    ) -> bool {
        let start = path[0];
        frame(
            &mut self.h,
            [
                egui::Event::ModifiersChanged(modifiers),
                egui::Event::PointerMoved(start),
            ],
        );
        frame(
            &mut self.h,
            [common::button(start, button, true, modifiers)],
        );
        let grabbed = with(&self.h, |e| e.gizmo().dragging());
        for (i, &p) in path.iter().enumerate().skip(1) {
            let mut events = vec![egui::Event::PointerMoved(p)];
            if escape_at == Some(i) {
                events.push(key(Key::Escape, true, modifiers));
                events.push(key(Key::Escape, false, modifiers));
            }
            frame(&mut self.h, events);
        }
        let end = path[path.len() - 1];
        frame(&mut self.h, [common::button(end, button, false, modifiers)]);
        grabbed
    }

    /// A path from `start` through `moves` more points, `spread` points apart at most.
    fn path_from(&mut self, start: Pos2, moves: usize, spread: f32) -> Vec<Pos2> {
        let mut path = vec![start];
        let mut at = start;
        for _ in 0..moves {
            at += egui::vec2(
                self.rng.signed() as f32 * spread,
                self.rng.signed() as f32 * spread,
            );
            path.push(at);
        }
        path
    }

    fn tap(&mut self, modifiers: Modifiers, k: Key) {
        tap(&mut self.h, modifiers, k);
    }

    // ---- Actions ----

    fn tool_key(&mut self) -> Outcome {
        let (k, tool) = pick(
            &mut self.rng,
            &[
                (Key::Num1, Tool::Static),
                (Key::Num2, Tool::Handle),
                (Key::Num3, Tool::Erase),
                (Key::Q, Tool::Navigate),
            ],
        );
        self.note(format!("{:3} key {k:?} (tool {tool:?})", self.step));
        self.tap(Modifiers::NONE, k);
        let now = with(&self.h, |e| e.tool());
        ensure(now == tool, || format!("key {k:?} gave the tool {now:?}"))
    }

    fn gizmo_kind_key(&mut self) -> Outcome {
        let (k, kind) = pick(
            &mut self.rng,
            &[
                (Key::W, GizmoKind::Translate),
                (Key::G, GizmoKind::Translate),
                (Key::E, GizmoKind::Rotate),
                (Key::R, GizmoKind::Rotate),
            ],
        );
        self.note(format!("{:3} key {k:?} (gizmo {kind:?})", self.step));
        self.tap(Modifiers::NONE, k);
        let now = with(&self.h, |e| e.gizmo().kind);
        ensure(now == kind, || format!("key {k:?} gave the gizmo {now:?}"))
    }

    fn view_key(&mut self) -> Outcome {
        let shift_ctrl = Modifiers::SHIFT | CTRL;
        let (m, k) = pick(
            &mut self.rng,
            &[
                (Modifiers::NONE, Key::F),
                (Modifiers::SHIFT, Key::F),
                (Modifiers::NONE, Key::Home),
                (Modifiers::NONE, Key::Period),
                (Modifiers::SHIFT, Key::Num1),
                (Modifiers::SHIFT, Key::Num3),
                (Modifiers::SHIFT, Key::Num7),
                (shift_ctrl, Key::Num1),
                (shift_ctrl, Key::Num3),
                (shift_ctrl, Key::Num7),
                (Modifiers::NONE, Key::Num5),
            ],
        );
        self.note(format!("{:3} key {m:?} {k:?} (view)", self.step));
        let tool = with(&self.h, |e| e.tool());
        self.tap(m, k);
        let now = with(&self.h, |e| e.tool());
        ensure(now == tool, || {
            format!("view key {k:?} changed the tool to {now:?}")
        })
    }

    fn nudge_key(&mut self) -> Outcome {
        let k = pick(
            &mut self.rng,
            &[
                Key::ArrowLeft,
                Key::ArrowRight,
                Key::ArrowUp,
                Key::ArrowDown,
                Key::PageUp,
                Key::PageDown,
            ],
        );
        let m = if self.rng.below(4) == 0 {
            Modifiers::SHIFT
        } else {
            Modifiers::NONE
        };
        self.note(format!("{:3} key {m:?} {k:?} (nudge)", self.step));
        let (undo_before, active) = with(&self.h, |e| {
            let active = e
                .session()
                .active_handle()
                .filter(|&a| a < e.session().constraints().handles.len());
            (e.undo_stack().undo_len(), active)
        });
        self.tap(m, k);
        let undo_after = with(&self.h, |e| e.undo_stack().undo_len());
        // One step more, unless the history's limits dropped old ones.
        let ok = match active {
            Some(_) => (1..=undo_before + 1).contains(&undo_after),
            None => undo_after == undo_before,
        };
        ensure(ok, || {
            format!(
                "a nudge of handle {active:?} left {undo_after} undo steps (from {undo_before})"
            )
        })
    }

    fn brush_key(&mut self) -> Outcome {
        let k = pick(&mut self.rng, &[Key::OpenBracket, Key::CloseBracket]);
        self.note(format!("{:3} key {k:?} (brush)", self.step));
        self.tap(Modifiers::NONE, k);
        let r = with(&self.h, |e| e.brush_radius_frac());
        ensure((0.002..=0.5).contains(&r), || format!("brush radius {r}"))
    }

    fn escape_key(&mut self) -> Outcome {
        self.note(format!("{:3} key Escape", self.step));
        self.tap(Modifiers::NONE, Key::Escape);
        Ok(())
    }

    /// Ctrl+Z: one step back, and the restored shape is held.
    fn undo_key(&mut self) -> Outcome {
        self.note(format!("{:3} key Ctrl+Z", self.step));
        let (undo, redo) = with(&self.h, |e| {
            (e.undo_stack().undo_len(), e.undo_stack().redo_len())
        });
        self.tap(CTRL, Key::Z);
        self.expect_history_step(undo, redo, true)
    }

    /// Ctrl+Shift+Z or Ctrl+Y: one step forward, and the restored shape is held.
    fn redo_key(&mut self) -> Outcome {
        let (m, k) = if self.rng.below(2) == 0 {
            (CTRL | Modifiers::SHIFT, Key::Z)
        } else {
            (CTRL, Key::Y)
        };
        self.note(format!("{:3} key {m:?} {k:?} (redo)", self.step));
        let (undo, redo) = with(&self.h, |e| {
            (e.undo_stack().undo_len(), e.undo_stack().redo_len())
        });
        self.tap(m, k);
        self.expect_history_step(undo, redo, false)
    }

    fn expect_history_step(&mut self, undo: usize, redo: usize, back: bool) -> Outcome {
        let (undo_now, redo_now) = with(&self.h, |e| {
            (e.undo_stack().undo_len(), e.undo_stack().redo_len())
        });
        let possible = if back { undo > 0 } else { redo > 0 };
        let expected = match (possible, back) {
            (false, _) => (undo, redo),
            (true, true) => (undo - 1, redo + 1),
            (true, false) => ((undo + 1).min(cactus_editor::undo::MAX_STEPS), redo - 1),
        };
        // The byte budget may drop old undo steps as well.
        let ok = redo_now == expected.1 && undo_now <= expected.0;
        ensure(ok, || {
            format!(
                "{} took the history from {undo}/{redo} to {undo_now}/{redo_now} \
                 (undo/redo steps)",
                if back { "undo" } else { "redo" }
            )
        })?;
        if possible {
            self.expect_held(2)?;
        }
        Ok(())
    }

    /// The shape stays as it is for `frames` frames (a restored shape is held).
    fn expect_held(&mut self, frames: usize) -> Outcome {
        let shape = common::cur_pos(&self.h);
        self.h.run_steps(frames);
        let after = common::cur_pos(&self.h);
        ensure(same_bits(&shape, &after), || {
            format!(
                "a restored shape moved in {frames} frames (status {})",
                common::status_word(&self.h)
            )
        })
    }

    /// Undo then redo: the positions, constraints and active handle come back bit for
    /// bit.
    fn undo_redo_round_trip(&mut self) -> Outcome {
        let frames = self.rng.below(3) as usize;
        let y = self.rng.below(2) == 0;
        self.note(format!(
            "{:3} undo, {frames} frames, redo ({}): bit for bit",
            self.step,
            if y { "Ctrl+Y" } else { "Ctrl+Shift+Z" }
        ));
        let (before, undo) = with(&self.h, |e| (snapshot(e), e.undo_stack().undo_len()));
        if undo == 0 {
            return Ok(());
        }
        self.tap(CTRL, Key::Z);
        let undone = with(&self.h, |e| e.undo_stack().undo_len());
        // One step back (the byte limit may drop old ones as well).
        ensure(undone < undo, || {
            format!("Ctrl+Z left {undone} undo steps of {undo}")
        })?;
        self.h.run_steps(frames);
        if y {
            self.tap(CTRL, Key::Y);
        } else {
            self.tap(CTRL | Modifiers::SHIFT, Key::Z);
        }
        let after = with(&self.h, |e| snapshot(e));
        ensure(after.constraints == before.constraints, || {
            "undo then redo changed the constraints".into()
        })?;
        ensure(after.active == before.active, || {
            format!(
                "undo then redo changed the active handle from {:?} to {:?}",
                before.active, after.active
            )
        })?;
        ensure(after.positions == before.positions, || {
            let moved = after
                .positions
                .iter()
                .zip(&before.positions)
                .filter(|(a, b)| a != b)
                .count();
            format!(
                "undo then redo changed {moved} of {} positions",
                before.positions.len()
            )
        })?;
        self.expect_held(2)
    }

    fn click(&mut self) -> Outcome {
        let at = self.target_point();
        let m = self.modifiers();
        let tool = with(&self.h, |e| e.tool());
        self.note(format!(
            "{:3} click at ({:.1}, {:.1}) {m:?}, tool {tool:?}",
            self.step, at.x, at.y
        ));
        frame(
            &mut self.h,
            [
                egui::Event::ModifiersChanged(m),
                egui::Event::PointerMoved(at),
                common::button(at, PointerButton::Primary, true, m),
            ],
        );
        frame(
            &mut self.h,
            [common::button(at, PointerButton::Primary, false, m)],
        );
        self.expect_released()
    }

    /// After a release no stroke holds the solver.
    fn expect_released(&self) -> Outcome {
        let hold = with(&self.h, |e| e.session().hold());
        ensure(!hold, || {
            "the solver is still held after the release".into()
        })
    }

    /// A paint stroke (static, handle or erase, picked by its key first).
    fn stroke(&mut self) -> Outcome {
        let (k, tool) = pick(
            &mut self.rng,
            &[
                (None, Tool::Static),
                (Some(Key::Num1), Tool::Static),
                (Some(Key::Num2), Tool::Handle),
                (Some(Key::Num2), Tool::Handle),
                (Some(Key::Num3), Tool::Erase),
            ],
        );
        if let Some(k) = k {
            self.note(format!(
                "{:3} key {k:?} (tool {tool:?}) for a stroke",
                self.step
            ));
            self.tap(Modifiers::NONE, k);
        }
        let tool = if k.is_some() {
            tool
        } else {
            with(&self.h, |e| e.tool())
        };
        let start = self.target_point();
        let moves = 1 + self.rng.below(3) as usize;
        let path = if self.rng.below(2) == 0 {
            self.path_from(start, moves, 60.0)
        } else {
            let mut path = vec![start];
            for _ in 0..moves {
                let p = self.target_point();
                path.push(p);
            }
            path
        };
        let m = self.modifiers();
        self.note(format!(
            "{:3} stroke {tool:?} {m:?} through {}",
            self.step,
            points(&path)
        ));
        self.pointer_drag(PointerButton::Primary, m, &path, None);
        self.expect_released()
    }

    fn box_select(&mut self) -> Outcome {
        let armed = self.rng.below(2) == 0;
        if armed {
            self.note(format!("{:3} button Box select", self.step));
            self.button_click("Box select");
        }
        let (a, b) = (self.view_point(), self.view_point());
        let m = if armed {
            self.modifiers()
        } else {
            Modifiers::ALT
        };
        self.note(format!(
            "{:3} box select{} {m:?} from ({:.1}, {:.1}) to ({:.1}, {:.1})",
            self.step,
            if armed { " (button)" } else { " (Alt)" },
            a.x,
            a.y,
            b.x,
            b.y
        ));
        let mid = a + (b - a) * 0.5;
        self.pointer_drag(PointerButton::Primary, m, &[a, mid, b], None);
        self.expect_released()
    }

    fn orbit_or_zoom(&mut self) -> Outcome {
        let start = self.view_point();
        match self.rng.below(3) {
            0 => {
                let delta = egui::vec2(
                    self.rng.signed() as f32 * 40.0,
                    self.rng.signed() as f32 * 40.0,
                );
                let m = if self.rng.below(2) == 0 {
                    Modifiers::NONE
                } else {
                    CTRL
                };
                self.note(format!(
                    "{:3} wheel {delta:?} {m:?} at ({:.1}, {:.1})",
                    self.step, start.x, start.y
                ));
                frame(
                    &mut self.h,
                    [
                        egui::Event::ModifiersChanged(m),
                        egui::Event::PointerMoved(start),
                        egui::Event::MouseWheel {
                            unit: egui::MouseWheelUnit::Point,
                            delta,
                            phase: egui::TouchPhase::Move,
                            modifiers: m,
                        },
                    ],
                );
                Ok(())
            }
            r => {
                let button = if r == 1 {
                    PointerButton::Middle
                } else {
                    PointerButton::Secondary
                };
                let path = self.path_from(start, 3, 50.0);
                self.note(format!(
                    "{:3} {button:?} drag through {}",
                    self.step,
                    points(&path)
                ));
                self.pointer_drag(button, Modifiers::NONE, &path, None);
                Ok(())
            }
        }
    }

    /// A drag on a part of the active handle's gizmo (arrow, centre or ring), sometimes
    /// cancelled with Esc.
    fn gizmo_drag(&mut self) -> Outcome {
        let Some((points_now, kind)) =
            with(&self.h, |e| e.gizmo_points().map(|p| (p, e.gizmo().kind)))
        else {
            self.note(format!(
                "{:3} gizmo drag: no gizmo, a stroke instead",
                self.step
            ));
            return self.stroke();
        };
        let (part, start) = match kind {
            GizmoKind::Translate => match self.rng.below(4) {
                3 => ("centre".to_string(), pos(points_now.center)),
                k => (format!("arrow {k}"), pos(points_now.translate[k as usize])),
            },
            GizmoKind::Rotate => {
                let k = self.rng.below(3) as usize;
                (format!("ring {k}"), pos(points_now.rotate[k]))
            }
        };
        let moves = 2 + self.rng.below(2) as usize;
        let path = self.path_from(start, moves, 60.0);
        let escape_at = (self.rng.below(8) == 0).then(|| 1 + self.rng.below(moves as u64) as usize);
        self.note(format!(
            "{:3} gizmo {kind:?} {part} drag through {}{}",
            self.step,
            points(&path),
            if let Some(i) = escape_at {
                format!(", Esc at move {i}")
            } else {
                String::new()
            }
        ));
        let (before, undo_before, settled) = with(&self.h, |e| {
            (
                snapshot(e),
                e.undo_stack().undo_len(),
                common::is_settled(e),
            )
        });
        let grabbed = self.pointer_drag(PointerButton::Primary, Modifiers::NONE, &path, escape_at);
        self.expect_released()?;
        let dragging = with(&self.h, |e| e.gizmo().dragging());
        ensure(!dragging, || "the gizmo drags on after the release".into())?;
        if !grabbed {
            // The point missed the gizmo (a part hidden edge-on, say): a stroke or an orbit.
            self.note(format!("{:3}   (the press missed the gizmo)", self.step));
        } else if escape_at.is_some() {
            let (after, undo_after) = with(&self.h, |e| (snapshot(e), e.undo_stack().undo_len()));
            ensure(after.constraints == before.constraints, || {
                "Esc in a gizmo drag did not restore the pose from before it".into()
            })?;
            // The drag's own step is taken back (the byte limit may have dropped an old
            // one to make room for it).
            let ok = undo_after == undo_before || (self.small_undo && undo_after < undo_before);
            ensure(ok, || {
                format!("Esc in a gizmo drag left {undo_after} undo steps of {undo_before}")
            })?;
            if settled {
                // The shape from before the drag, bit for bit (once the frames ran).
                self.h.run_steps(2);
                let after = with(&self.h, |e| snapshot(e));
                ensure(after.positions == before.positions, || {
                    "Esc in a gizmo drag did not restore the shape from before it".into()
                })?;
            }
        }
        Ok(())
    }

    /// Clicks a side-panel button by its label (the first of that name); false if there
    /// is none.
    fn button_click(&mut self, label: &str) -> bool {
        self.click_node(label, false, true)
    }

    /// Clicks the first widget with this label (or value) with the pointer, as kittest
    /// does: hover, press, release at its centre, a frame each, and a frame more (without
    /// what the click closed). A widget of the side panel below its fold is scrolled into
    /// view first. False if there is none (or it cannot be brought into view).
    fn click_node(&mut self, text: &str, by_value: bool, in_side_panel: bool) -> bool {
        // Nothing held (with the next frame): a kittest click has no modifiers.
        self.h
            .input_mut()
            .events
            .push(egui::Event::ModifiersChanged(Modifiers::NONE));
        // The side panel's visible part, at least: left of the view, as tall as the view.
        let shown = |h: &H| {
            let view = with(h, |e| e.view().rect);
            let panel = egui::Rect::from_min_max(
                egui::pos2(0.0, view.min.y),
                egui::pos2(view.min.x, view.max.y),
            );
            find(h, text, by_value).map(|n| (n.rect(), panel.contains_rect(n.rect())))
        };
        let Some((_, visible)) = shown(&self.h) else {
            return false;
        };
        if in_side_panel && !visible {
            if let Some(node) = find(&self.h, text, by_value) {
                node.scroll_to_me();
            }
            // The scroll is animated.
            self.h.run_steps(4);
            if !shown(&self.h).is_some_and(|(_, visible)| visible) {
                return false;
            }
        }
        // Layout may still move it (the panel's width follows its content a frame
        // late): the pointer follows until it rests on the widget's centre.
        let mut at = None;
        for _ in 0..6 {
            let Some((rect, _)) = shown(&self.h) else {
                return false;
            };
            if at == Some(rect.center()) {
                break;
            }
            at = Some(rect.center());
            frame(&mut self.h, [egui::Event::PointerMoved(rect.center())]);
        }
        let Some(at) = at else {
            return false;
        };
        for pressed in [true, false] {
            frame(
                &mut self.h,
                [common::button(
                    at,
                    PointerButton::Primary,
                    pressed,
                    Modifiers::NONE,
                )],
            );
        }
        self.h.step();
        true
    }

    fn button(&mut self, label: &'static str) -> Outcome {
        self.note(format!("{:3} button {label}", self.step));
        let clicked = self.button_click(label);
        if clicked && label == "Reset pose" {
            let t = with(&self.h, |e| {
                e.session()
                    .constraints()
                    .handles
                    .iter()
                    .map(|h| h.transform)
                    .collect::<Vec<_>>()
            });
            let identity = cactus_arap::RigidTransform::IDENTITY;
            ensure(
                t.iter()
                    .all(|t| t.rotation == identity.rotation && t.translation == [0.0; 3]),
                || format!("Reset pose left the handles at {t:?}"),
            )?;
        }
        Ok(())
    }

    fn suggested_move(&mut self) -> Outcome {
        self.note(format!("{:3} button Try the suggested move", self.step));
        let offered = with(&self.h, |e| {
            e.suggested_move()
                .filter(|_| !e.session().constraints().handles.is_empty())
        });
        let clicked = self.button_click("Try the suggested move");
        if let (Some(m), true) = (offered, clicked) {
            let t = with(&self.h, |e| e.session().constraints().handles[0].transform);
            ensure(t.translation == m.translation, || {
                format!("the suggested move left the handle at {t:?}")
            })?;
        }
        Ok(())
    }

    fn active_handle(&mut self) -> Outcome {
        let handles = with(&self.h, |e| e.session().constraints().handles.len());
        if handles == 0 {
            return self.click();
        }
        let k = self.rng.below(handles as u64) as usize;
        self.note(format!("{:3} button #{}", self.step, k + 1));
        if self.button_click(&format!("#{}", k + 1)) {
            let active = with(&self.h, |e| e.session().active_handle());
            ensure(active == Some(k), || {
                format!("the button #{} made {active:?} active", k + 1)
            })?;
        }
        Ok(())
    }

    fn apply_as_rest(&mut self) -> Outcome {
        let answer = pick(&mut self.rng, &["Apply", "Apply", "Cancel"]);
        self.note(format!(
            "{:3} button Apply as rest (then {answer} if asked)",
            self.step
        ));
        let before = with(&self.h, |e| snapshot(e));
        if !self.button_click("Apply as rest") {
            return Ok(());
        }
        let asked = self.h.query_by_label("Apply as rest?").is_some();
        if asked {
            // The dialog is over the view, not in the side panel.
            self.click_node(answer, false, false);
            let open = self.h.query_by_label("Apply as rest?").is_some();
            ensure(!open, || format!("{answer} left the confirmation open"))?;
        }
        let (after, undo, identity) = with(&self.h, |e| {
            let identity = e.session().constraints().handles.iter().all(|h| {
                h.transform.translation == [0.0; 3]
                    && h.transform.rotation == cactus_arap::RigidTransform::IDENTITY.rotation
            });
            (
                snapshot(e),
                e.undo_stack().undo_len() + e.undo_stack().redo_len(),
                identity,
            )
        });
        if !asked || answer == "Apply" {
            ensure(undo == 0 && identity, || {
                format!("after Apply as rest: {undo} undo steps, handles at identity: {identity}")
            })?;
        } else {
            ensure(after.constraints == before.constraints, || {
                "Cancel changed the constraints".into()
            })?;
        }
        Ok(())
    }

    /// The energy through the side panel's menu.
    fn energy_menu(&mut self) -> Outcome {
        let names = ["spokes", "spokes-and-rims", "smooth-rotations"];
        let target = pick(&mut self.rng, &names);
        let current = with(&self.h, |e| match e.session().options().energy {
            EnergyKind::Spokes => "spokes",
            EnergyKind::SpokesAndRims => "spokes-and-rims",
            EnergyKind::SmoothRotations => "smooth-rotations",
        });
        self.note(format!("{:3} energy menu: {current} → {target}", self.step));
        if !self.click_node(current, true, true) {
            return Err(format!("no energy menu showing {current}"));
        }
        if !self.click_node(target, false, false) {
            return Err(format!("the energy menu has no {target}"));
        }
        let now = with(&self.h, |e| e.session().options().energy);
        let expected = match target {
            "spokes" => EnergyKind::Spokes,
            "spokes-and-rims" => EnergyKind::SpokesAndRims,
            _ => EnergyKind::SmoothRotations,
        };
        ensure(now == expected, || {
            format!("the energy menu chose {now:?}, not {target}")
        })
    }

    /// A solver setting through the editor's options (what the side panel's combo boxes,
    /// sliders and fields set).
    fn solver_setting(&mut self) -> Outcome {
        let r = self.rng.below(6);
        let choice = self.rng.below(60) as usize;
        let line = with(&self.h, |e| {
            let (mut options, mut run) = (*e.session().options(), *e.session().run());
            let o = &mut options;
            let line = match r {
                0 => {
                    o.weights = [
                        WeightKind::Cotan,
                        WeightKind::CotanClamped,
                        WeightKind::CotanAngleClamped,
                        WeightKind::Uniform,
                    ][choice % 4];
                    format!("weights {:?}", o.weights)
                }
                1 => {
                    o.smoothness = [0.0, 1e-4, 0.02, 0.3, 1.0][choice % 5];
                    format!("smoothness {}", o.smoothness)
                }
                2 => {
                    o.method =
                        [Method::Anderson, Method::Multilevel, Method::LocalGlobal][choice % 3];
                    format!("method {:?}", o.method)
                }
                3 => {
                    run.max_iterations = [1, 2, 5, 50, 10_000][choice % 5];
                    format!("safety limit {}", run.max_iterations)
                }
                4 => {
                    run.stop = [StopKind::Gradient, StopKind::EnergyChange][choice % 2];
                    run.tolerance = run.stop.default_tolerance();
                    format!("stop {:?}", run.stop)
                }
                _ => {
                    run.tolerance = [1e-12, 1e-6, 1e-3, 1e-1][choice % 4];
                    format!("tolerance {}", run.tolerance)
                }
            };
            e.set_solver_options(options);
            e.set_run_options(run);
            line
        });
        self.note(format!("{:3} setting: {line}", self.step));
        self.h.step();
        Ok(())
    }

    fn drop_file(&mut self, name: &str, bytes: Vec<u8>) {
        self.h
            .input_mut()
            .dropped_files
            .push(Arc::new(DroppedBytes {
                path: PathBuf::from(format!("/monkey/{name}")),
                bytes,
            }));
        self.h.step();
    }

    /// Checks a drop: loaded (`loaded` says how), or failed with an error naming the file
    /// and nothing changed.
    fn expect_drop(
        &self,
        name: &str,
        expect: Expect,
        before: &LoadState,
        messages_before: usize,
        loaded: impl FnOnce(&Editor) -> Outcome,
    ) -> Outcome {
        with(&self.h, |e| {
            let last = last_message(e);
            let failed = message_count(e) > messages_before
                && last
                    .as_ref()
                    .is_some_and(|(l, m)| *l == Level::Error && m.starts_with(name));
            if failed {
                ensure(expect != Expect::Load, || {
                    format!("{name} did not load: {last:?}")
                })?;
                ensure(load_state(e, before.positions.is_some()) == *before, || {
                    format!("{name} failed to load ({last:?}) but changed the editor")
                })
            } else {
                ensure(expect != Expect::Fail, || {
                    format!("{name} should fail to load, but the last message is {last:?}")
                })?;
                loaded(e)
            }
        })
    }

    fn drop_mesh(&mut self, broken: bool) -> Outcome {
        let (name, bytes, expect, what, vertices) = if broken {
            let (name, bytes, expect, what) = broken_mesh_file(&mut self.rng);
            (name, bytes, expect, what, None)
        } else {
            let (name, bytes, n) = mesh_file(&mut self.rng);
            (name, bytes, Expect::Load, "valid", n)
        };
        self.note(format!(
            "{:3} drop mesh {name} ({what}, {} bytes)",
            self.step,
            bytes.len()
        ));
        let (before, messages_before) = with(&self.h, |e| {
            (load_state(e, common::is_settled(e)), message_count(e))
        });
        self.drop_file(&name, bytes);
        self.expect_drop(&name, expect, &before, messages_before, |e| {
            let doc = e.doc().expect("mesh");
            ensure(doc.name == name, || {
                format!("dropped {name}, the mesh is {}", doc.name)
            })?;
            if let Some(n) = vertices {
                ensure(doc.vertex_count() == n, || {
                    format!("{name}: {} vertices, not {n}", doc.vertex_count())
                })?;
            }
            ensure(
                e.session().constraints().is_empty() && e.undo_stack().undo_len() == 0,
                || format!("{name} opened with constraints or undo steps"),
            )
        })
    }

    fn drop_scene(&mut self, valid: bool) -> Outcome {
        let (n, diag) = with(&self.h, |e| (e.vertex_count(), e.mesh_diagonal()));
        let (bytes, expect, what, scene) = if valid {
            let scene = valid_scene(&mut self.rng, n, diag);
            (
                scene.to_json_pretty().into_bytes(),
                Expect::Load,
                "valid",
                Some(scene),
            )
        } else {
            let (bytes, expect, what) = broken_scene(&mut self.rng, n, diag);
            (bytes, expect, what, None)
        };
        let name = "monkey.scene.json";
        self.note(format!(
            "{:3} drop scene ({what}): {}",
            self.step,
            String::from_utf8_lossy(&bytes)
                .split_whitespace()
                .collect::<String>()
        ));
        let (before, messages_before) = with(&self.h, |e| {
            (load_state(e, common::is_settled(e)), message_count(e))
        });
        self.drop_file(name, bytes);
        self.expect_drop(name, expect, &before, messages_before, |e| {
            if let Some(scene) = &scene {
                // As read back from the file (serde_json may round a float's last bit).
                let scene = Scene::from_json(&scene.to_json_pretty())
                    .map_err(|err| format!("the valid scene does not parse: {err}"))?;
                let expected = scene
                    .constraints()
                    .map_err(|err| format!("the valid scene is not: {err}"))?
                    .normalized();
                ensure(
                    constraint_bits(e.session().constraints()) == constraint_bits(&expected),
                    || "the loaded scene's constraints differ from the file's".into(),
                )?;
                ensure(*e.session().options() == scene.solver_options(), || {
                    "the loaded scene's solver options differ from the file's".into()
                })?;
                ensure(*e.session().run() == scene.run_options(), || {
                    "the loaded scene's run options differ from the file's".into()
                })?;
            }
            Ok(())
        })
    }

    fn load_demo(&mut self, name: &str) -> Outcome {
        self.note(format!("{:3} load demo {name}", self.step));
        with(&self.h, |e| e.load_demo(name))?;
        self.h.step();
        Ok(())
    }
}

/// The first widget with this label, or this value.
fn find<'h>(h: &'h H, text: &'h str, by_value: bool) -> Option<egui_kittest::Node<'h>> {
    if by_value {
        h.query_all_by_value(text).next()
    } else {
        h.query_all_by_label(text).next()
    }
}

/// Screen points for the log.
fn points(path: &[Pos2]) -> String {
    path.iter()
        .map(|p| format!("({:.1}, {:.1})", p.x, p.y))
        .collect::<Vec<_>>()
        .join(" ")
}
