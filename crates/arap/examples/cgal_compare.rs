//! Our solver against CGAL's `Surface_mesh_deformation` on the same scenes: energy,
//! shape and time per iteration. A benchmark/development tool (it runs the C++ program of
//! `tools/cgal-sre/`, built by `scripts/cgal-compare.sh`), not a test.
//!
//! ```text
//! cargo build --release -p cactus-arap --example cgal_compare
//! ./target/release/examples/cgal_compare --cgal target/cgal-sre/sre_arap MESH... [options]
//! ```
//! Options:
//! - `--cgal PATH`: the `sre_arap` binary (default `target/cgal-sre/sre_arap`).
//! - `--algorithm sre|arap|rims` (default `sre`): CGAL's `SRE_ARAP`, `ORIGINAL_ARAP` or
//!   `SPOKES_AND_RIMS`.
//! - `--solver JSON`: our solver options, parsed as SCENE.json's `"solver"` object; a
//!   missing `"method"` is `local-global`. Default per algorithm: `sre`
//!   `{"energy":"smooth-rotations","smoothness":0.02,"weights":"cotan-angle-clamped","method":"local-global"}`,
//!   `arap` `{"energy":"spokes","weights":"cotan-clamped","method":"local-global"}`, `rims`
//!   `{"energy":"spokes-and-rims","weights":"cotan-clamped","method":"local-global"}`.
//! - `--alpha A`: CGAL's SRE alpha (default: the JSON's `"smoothness"`, else 0.02).
//! - `--edits bbox,twist` (default both): converge.rs's edits: the bottom 10% static and
//!   the top 10% rotated `--degrees` (default 90) and moved `--move` (default 0.5) × the
//!   longest extent; or two handles turned by ∓`--degrees`/2 about the longest axis.
//! - `--iterations N` (default 100): iterations of each solver, no early stop.
//! - `--start rest|laplacian` (default `rest`): ours starts from the rest shape with the
//!   handles at their targets (`Init::Rest`) and runs N iterations. CGAL starts with every
//!   rotation the identity, so its first iteration is the naive Laplacian solve;
//!   `laplacian` makes ours do the same (`Init::Laplacian`, then N − 1 iterations, the
//!   same sequence of global solves as CGAL's N).
//! - `--json`: one JSON object per row after the table. `--keep DIR`: write the OFF,
//!   constraint and CGAL output files there (default: a temporary directory, removed).
//!
//! For each mesh × edit: both energies evaluated by our `ArapSolver::energy` with our
//! options, their relative difference `(E_cgal − E_ours)/E_ours`, the RMS and max
//! distance between the two shapes over the bounding-box diagonal, CGAL's and our ms per
//! iteration (medians of single iterations) and their ratio. Vertices in no triangle are
//! left out of CGAL's mesh (CGAL needs every region-of-interest vertex in a face) and of
//! the differences; components with no constrained vertex, which ours holds at rest, are
//! static vertices for CGAL.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use cactus_arap::protocol::{bbox_constraints, twist_constraints};
use cactus_arap::{ArapSolver, ConstraintSet, Init, Method, Scene, SolverOptions, VertexRole};

struct Args {
    meshes: Vec<String>,
    cgal: PathBuf,
    algorithm: String,
    solver_json: Option<String>,
    alpha: Option<f64>,
    edits: Vec<String>,
    degrees: f64,
    move_fraction: f64,
    iterations: usize,
    /// Our starts: `false` rest, `true` the Laplacian solve.
    starts: Vec<bool>,
    json: bool,
    keep: Option<PathBuf>,
}

fn usage() -> ! {
    eprintln!(
        "usage: cgal_compare MESH... [--cgal PATH] [--algorithm sre|arap|rims] [--solver JSON] \
         [--alpha A] [--edits bbox,twist] [--degrees D] [--move F] [--iterations N] \
         [--start rest,laplacian] [--json] [--keep DIR]"
    );
    std::process::exit(2);
}

fn parse_args() -> Args {
    let mut args = std::env::args().skip(1);
    let mut out = Args {
        meshes: Vec::new(),
        cgal: PathBuf::from("target/cgal-sre/sre_arap"),
        algorithm: "sre".into(),
        solver_json: None,
        alpha: None,
        edits: vec!["bbox".into(), "twist".into()],
        degrees: 90.0,
        move_fraction: 0.5,
        iterations: 100,
        starts: vec![false],
        json: false,
        keep: None,
    };
    let value = |args: &mut std::iter::Skip<std::env::Args>| -> String {
        args.next().unwrap_or_else(|| usage())
    };
    let num = |s: String| -> f64 { s.parse().unwrap_or_else(|_| usage()) };
    while let Some(a) = args.next() {
        match a.as_str() {
            "--cgal" => out.cgal = value(&mut args).into(),
            "--algorithm" => {
                out.algorithm = value(&mut args);
                if !["sre", "arap", "rims"].contains(&out.algorithm.as_str()) {
                    usage();
                }
            }
            "--solver" => out.solver_json = Some(value(&mut args)),
            "--alpha" => out.alpha = Some(num(value(&mut args))),
            "--edits" => {
                out.edits = value(&mut args).split(',').map(str::to_owned).collect();
                if out.edits.iter().any(|e| e != "bbox" && e != "twist") {
                    usage();
                }
            }
            "--degrees" => out.degrees = num(value(&mut args)),
            "--move" => out.move_fraction = num(value(&mut args)),
            "--iterations" => {
                out.iterations = value(&mut args).parse().unwrap_or_else(|_| usage());
                if out.iterations == 0 {
                    usage();
                }
            }
            "--start" => {
                out.starts = value(&mut args)
                    .split(',')
                    .map(|s| match s {
                        "rest" => false,
                        "laplacian" => true,
                        _ => usage(),
                    })
                    .collect();
            }
            "--json" => out.json = true,
            "--keep" => out.keep = Some(value(&mut args).into()),
            _ if a.starts_with("--") => usage(),
            _ => out.meshes.push(a),
        }
    }
    if out.meshes.is_empty() {
        usage();
    }
    out
}

fn fail(what: &str, e: impl std::fmt::Display) -> ! {
    eprintln!("cgal_compare: {what}: {e}");
    std::process::exit(1);
}

/// Our default options for a CGAL algorithm, as SCENE.json's "solver" object.
fn default_solver_json(algorithm: &str) -> &'static str {
    match algorithm {
        "arap" => r#"{"energy":"spokes","weights":"cotan-clamped","method":"local-global"}"#,
        "rims" => {
            r#"{"energy":"spokes-and-rims","weights":"cotan-clamped","method":"local-global"}"#
        }
        _ => {
            r#"{"energy":"smooth-rotations","smoothness":0.02,"weights":"cotan-angle-clamped","method":"local-global"}"#
        }
    }
}

/// Our options from the JSON, parsed as SCENE.json's "solver" object (so that this
/// example needs no option that may not exist yet), with `local-global` when the JSON
/// names no method; and CGAL's alpha (the JSON's "smoothness", else CGAL's 0.02).
fn solver_options(json: &str) -> (SolverOptions, f64) {
    let value: serde_json::Value =
        serde_json::from_str(json).unwrap_or_else(|e| fail("--solver", e));
    let scene_text = format!("{{\"solver\": {json}}}");
    let mut scene = Scene::from_json(&scene_text).unwrap_or_else(|e| fail("--solver", e));
    if scene.solver.method.is_none() {
        scene.solver.method = Some(Method::LocalGlobal);
    }
    let alpha = value
        .get("smoothness")
        .and_then(serde_json::Value::as_f64)
        .unwrap_or(0.02);
    (scene.solver_options(), alpha)
}

/// What CGAL's program wrote.
struct CgalRun {
    positions: Vec<[f64; 3]>,
    preprocess_ms: f64,
    /// Median of single iterations when they gave the same bits, else total / N.
    ms_per_iteration: f64,
    per_iteration_median: bool,
}

fn header_value(line: &str, key: &str) -> Option<f64> {
    let mut it = line.split_whitespace();
    while let Some(w) = it.next() {
        if w == key {
            return it.next().and_then(|v| v.parse().ok());
        }
    }
    None
}

fn read_cgal_output(path: &Path, n: usize) -> Result<CgalRun, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut positions = Vec::with_capacity(n);
    let mut header = "";
    let mut footer = "";
    for line in text.lines() {
        if line.starts_with('#') {
            if header.is_empty() {
                header = line;
            } else {
                footer = line;
            }
            continue;
        }
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|s| s.parse().map_err(|_| format!("bad number in '{line}'")))
            .collect::<Result<_, _>>()?;
        if v.len() != 3 {
            return Err(format!("expected x y z, got '{line}'"));
        }
        positions.push([v[0], v[1], v[2]]);
    }
    if positions.len() != n {
        return Err(format!(
            "{} positions for {n} vertices in {}",
            positions.len(),
            path.display()
        ));
    }
    let get = |line: &str, key: &str| {
        header_value(line, key).ok_or_else(|| format!("no {key} in {}", path.display()))
    };
    let median = header_value(footer, "median_ms_per_iteration").filter(|m| m.is_finite());
    let bitwise = header_value(footer, "per_iteration_bitwise") == Some(1.0);
    let per_iteration_median = bitwise && median.is_some();
    Ok(CgalRun {
        positions,
        preprocess_ms: get(header, "preprocess_ms")?,
        ms_per_iteration: match median {
            Some(m) if bitwise => m,
            _ => get(footer, "ms_per_iteration")?,
        },
        per_iteration_median,
    })
}

/// One row of the table.
struct Row {
    mesh: String,
    vertices: usize,
    edit: String,
    /// Our start: "rest" or "laplacian".
    start: &'static str,
    /// Why there is no comparison (CGAL refused the mesh, …).
    note: Option<String>,
    energy_ours: f64,
    energy_cgal: f64,
    rms_over_diag: f64,
    max_over_diag: f64,
    cgal_ms: f64,
    cgal_median: bool,
    ours_ms: f64,
    cgal_preprocess_ms: f64,
    ours_setup_ms: f64,
}

impl Row {
    fn failed(mesh: &str, vertices: usize, edit: &str, start: &'static str, note: String) -> Self {
        Row {
            mesh: mesh.into(),
            vertices,
            edit: edit.into(),
            start,
            note: Some(note),
            energy_ours: f64::NAN,
            energy_cgal: f64::NAN,
            rms_over_diag: f64::NAN,
            max_over_diag: f64::NAN,
            cgal_ms: f64::NAN,
            cgal_median: false,
            ours_ms: f64::NAN,
            cgal_preprocess_ms: f64::NAN,
            ours_setup_ms: f64::NAN,
        }
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let k = v.len() / 2;
    if v.len() % 2 == 1 {
        v[k]
    } else {
        0.5 * (v[k - 1] + v[k])
    }
}

/// The mesh as OFF with only the vertices some triangle uses (`new_index` not
/// `u32::MAX`), in our order.
fn off_text(positions: &[[f64; 3]], triangles: &[[u32; 3]], new_index: &[u32]) -> String {
    let kept: Vec<&[f64; 3]> = positions
        .iter()
        .zip(new_index)
        .filter(|(_, i)| **i != u32::MAX)
        .map(|(p, _)| p)
        .collect();
    let mut s = String::with_capacity(kept.len() * 60 + triangles.len() * 24);
    let _ = writeln!(s, "OFF\n{} {} 0", kept.len(), triangles.len());
    for p in kept {
        // Shortest round-trip decimal: CGAL reads back the same bits.
        let _ = writeln!(s, "{} {} {}", p[0], p[1], p[2]);
    }
    for t in triangles {
        let m = |v: u32| new_index[v as usize];
        let _ = writeln!(s, "3 {} {} {}", m(t[0]), m(t[1]), m(t[2]));
    }
    s
}

struct Context<'a> {
    args: &'a Args,
    options: SolverOptions,
    alpha: f64,
    dir: &'a Path,
}

/// CGAL's numbering: the vertices some triangle uses, in our order (`u32::MAX` for the
/// others), and its inverse.
fn cgal_numbering(referenced: &[bool]) -> (Vec<u32>, Vec<usize>) {
    let mut new_index = vec![u32::MAX; referenced.len()];
    let mut old_index = Vec::new();
    for (v, &r) in referenced.iter().enumerate() {
        if r {
            new_index[v] = old_index.len() as u32;
            old_index.push(v);
        }
    }
    (new_index, old_index)
}

/// One mesh as CGAL sees it.
struct CgalMesh<'a> {
    name: &'a str,
    mesh: &'a cactus_mesh::TriMesh,
    referenced: &'a [bool],
    new_index: &'a [u32],
    old_index: &'a [usize],
    off_path: &'a Path,
    /// File name stem for the constraint and output files.
    files: &'a str,
}

/// One row per start of ours (`--start`), against one CGAL run.
fn compare(ctx: &Context, m: &CgalMesh, edit: &str) -> Vec<Row> {
    let CgalMesh {
        name,
        mesh,
        referenced,
        new_index,
        old_index,
        off_path,
        files,
    } = *m;
    let args = ctx.args;
    let n = mesh.positions.len();
    let cons: ConstraintSet = match edit {
        "bbox" => bbox_constraints(
            &mesh.positions,
            Some(referenced),
            args.degrees,
            args.move_fraction,
        ),
        _ => twist_constraints(&mesh.positions, Some(referenced), args.degrees),
    };
    let edit_label = match edit {
        "bbox" => format!("bbox {}°+{}", args.degrees, args.move_fraction),
        _ => format!("twist ±{}°", args.degrees / 2.0),
    };
    let failed = |note: String| {
        let all = args
            .starts
            .iter()
            .map(|&l| start_name(l))
            .collect::<Vec<_>>();
        Row::failed(
            name,
            n,
            &edit_label,
            if all.len() == 1 { all[0] } else { "-" },
            note,
        )
    };
    let t = Instant::now();
    let mut solver = match ArapSolver::new(&mesh.positions, &mesh.triangles, &cons, &ctx.options) {
        Ok(s) => s,
        Err(e) => return vec![failed(format!("our setup: {e}"))],
    };
    let ours_setup_ms = t.elapsed().as_secs_f64() * 1e3;

    let targets: HashMap<u32, [f64; 3]> = solver.targets().collect();
    let mut cons_text = String::new();
    let _ = writeln!(
        cons_text,
        "# {name} {edit_label}: s IDX (static), h IDX X Y Z (handle target)"
    );
    for (v, role) in solver.roles().iter().enumerate() {
        let i = new_index[v];
        match role {
            VertexRole::Static | VertexRole::UnconstrainedComponent if i != u32::MAX => {
                let _ = writeln!(cons_text, "s {i}");
            }
            VertexRole::Handle(_) if i != u32::MAX => {
                let p = targets[&(v as u32)];
                let _ = writeln!(cons_text, "h {i} {} {} {}", p[0], p[1], p[2]);
            }
            _ => {}
        }
    }
    let cons_path = ctx.dir.join(format!("{files}.{edit}.constraints.txt"));
    let out_path = ctx
        .dir
        .join(format!("{files}.{edit}.{}.txt", args.algorithm));
    if let Err(e) = std::fs::write(&cons_path, cons_text) {
        fail(&cons_path.display().to_string(), e);
    }

    let output = Command::new(&args.cgal)
        .arg(off_path)
        .arg(&cons_path)
        .arg(args.iterations.to_string())
        .arg(format!("{:e}", ctx.alpha))
        .arg(&out_path)
        .arg("--algorithm")
        .arg(&args.algorithm)
        .output()
        .unwrap_or_else(|e| fail(&args.cgal.display().to_string(), e));
    if !output.status.success() {
        let err = String::from_utf8_lossy(&output.stderr);
        let err = err.trim().replace('\n', "; ");
        return vec![failed(format!("CGAL failed: {err}"))];
    }
    let cgal = match read_cgal_output(&out_path, old_index.len()) {
        Ok(c) => c,
        Err(e) => return vec![failed(format!("CGAL output: {e}"))],
    };

    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &v in old_index {
        for k in 0..3 {
            lo[k] = lo[k].min(mesh.positions[v][k]);
            hi[k] = hi[k].max(mesh.positions[v][k]);
        }
    }
    let diag = ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2)).sqrt();
    let mut rows = Vec::new();
    for &laplacian in &args.starts {
        // Ours, on the same scene, no early stop: from rest (N iterations), or from the
        // Laplacian solve (N − 1 more: CGAL's sequence of N global solves).
        let iterations = if laplacian {
            solver.init_positions(Init::Laplacian);
            args.iterations - 1
        } else {
            solver.init_positions(Init::Rest);
            args.iterations
        };
        let mut ms = Vec::with_capacity(iterations);
        let mut error = None;
        for _ in 0..iterations {
            match solver.iterate() {
                Ok(s) => ms.push(s.ms),
                Err(e) => {
                    error = Some(e);
                    break;
                }
            }
        }
        if let Some(e) = error {
            let mut row = failed(format!("our iteration: {e}"));
            row.start = start_name(laplacian);
            rows.push(row);
            continue;
        }
        let ours = solver.positions();
        // CGAL's shape in our numbering (unreferenced vertices as ours: not compared).
        let mut theirs = ours.clone();
        for (i, &v) in old_index.iter().enumerate() {
            theirs[v] = cgal.positions[i];
        }
        let mut energy = |p: &[[f64; 3]]| solver.energy(p).unwrap_or_else(|e| fail("energy", e));
        let energy_ours = energy(&ours);
        let energy_cgal = energy(&theirs);
        let mut sum = 0.0;
        let mut max: f64 = 0.0;
        for &v in old_index {
            let d2: f64 = (0..3).map(|k| (ours[v][k] - theirs[v][k]).powi(2)).sum();
            sum += d2;
            max = max.max(d2.sqrt());
        }
        let rms = (sum / old_index.len().max(1) as f64).sqrt();
        rows.push(Row {
            energy_ours,
            energy_cgal,
            rms_over_diag: rms / diag,
            max_over_diag: max / diag,
            cgal_ms: cgal.ms_per_iteration,
            cgal_median: cgal.per_iteration_median,
            ours_ms: median(ms),
            cgal_preprocess_ms: cgal.preprocess_ms,
            ours_setup_ms,
            note: None,
            ..Row::failed(name, n, &edit_label, start_name(laplacian), String::new())
        });
    }
    rows
}

fn start_name(laplacian: bool) -> &'static str {
    if laplacian { "laplacian" } else { "rest" }
}

/// Threads of our local step: rayon's pool with the `parallel` feature, else 1.
fn our_threads() -> usize {
    #[cfg(feature = "parallel")]
    {
        rayon::current_num_threads()
    }
    #[cfg(not(feature = "parallel"))]
    {
        1
    }
}

fn main() {
    let args = parse_args();
    let json = args
        .solver_json
        .clone()
        .unwrap_or_else(|| default_solver_json(&args.algorithm).to_string());
    let (options, json_alpha) = solver_options(&json);
    let alpha = args.alpha.unwrap_or(json_alpha);
    if !args.cgal.is_file() {
        fail(
            &args.cgal.display().to_string(),
            "not found (scripts/cgal-compare.sh builds it)",
        );
    }
    let (dir, remove) = match &args.keep {
        Some(d) => (d.clone(), false),
        None => (
            std::env::temp_dir().join(format!("cactus-cgal-compare-{}", std::process::id())),
            true,
        ),
    };
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| fail(&dir.display().to_string(), e));
    let threads = our_threads();
    let ctx = Context {
        args: &args,
        options,
        alpha,
        dir: &dir,
    };
    println!(
        "CGAL {} (alpha {alpha}) vs ours {json} ({:?}, {:?}, {:?}); {} iterations each, no \
         early stop; CGAL starts with the Laplacian solve (identity rotations), ours from \
         start rest: Init::Rest + N iterations, laplacian: Init::Laplacian + N − 1 \
         (CGAL's sequence); ours on {threads} thread{}",
        args.algorithm,
        options.energy,
        options.weights,
        options.method,
        args.iterations,
        if threads == 1 { "" } else { "s" },
    );
    println!();
    println!(
        "| mesh | vertices | edit | start | E ours | E CGAL | (E_CGAL − E_ours)/E_ours | RMS Δx / diag \
         | max Δx / diag | CGAL ms/it | ours ms/it | CGAL/ours | CGAL preprocess ms | ours setup ms |"
    );
    println!("|---|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut rows = Vec::new();
    for (k, path) in args.meshes.iter().enumerate() {
        let name = Path::new(path)
            .file_name()
            .map_or_else(|| path.clone(), |s| s.to_string_lossy().into_owned());
        let loaded = std::fs::read(path)
            .map_err(|e| e.to_string())
            .and_then(|b| cactus_mesh::load_bytes(path, &b).map_err(|e| e.to_string()));
        let mesh = match loaded {
            Ok(l) => l.mesh,
            Err(e) => {
                let row = Row::failed(&name, 0, "-", "-", format!("cannot load: {e}"));
                print_row(&row);
                rows.push(row);
                continue;
            }
        };
        let referenced = cactus_mesh::referenced_mask(&mesh);
        let files = format!(
            "{k}-{}",
            name.replace(|c: char| !c.is_ascii_alphanumeric(), "_")
        );
        let (new_index, old_index) = cgal_numbering(&referenced);
        let off_path = dir.join(format!("{files}.off"));
        std::fs::write(
            &off_path,
            off_text(&mesh.positions, &mesh.triangles, &new_index),
        )
        .unwrap_or_else(|e| fail(&off_path.display().to_string(), e));
        let m = CgalMesh {
            name: &name,
            mesh: &mesh,
            referenced: &referenced,
            new_index: &new_index,
            old_index: &old_index,
            off_path: &off_path,
            files: &files,
        };
        for edit in &args.edits {
            for row in compare(&ctx, &m, edit) {
                print_row(&row);
                rows.push(row);
            }
        }
        let unreferenced = referenced.iter().filter(|&&r| !r).count();
        if unreferenced > 0 {
            eprintln!(
                "cgal_compare: {name}: {unreferenced} vertices in no triangle left out of CGAL's mesh"
            );
        }
    }
    let notes: Vec<&Row> = rows.iter().filter(|r| r.note.is_some()).collect();
    if !notes.is_empty() {
        println!();
        for r in notes {
            println!(
                "- {} {} ({}): {}",
                r.mesh,
                r.edit,
                r.start,
                r.note.as_deref().unwrap_or("")
            );
        }
    }
    if rows.iter().any(|r| r.note.is_none() && !r.cgal_median) {
        println!();
        println!("(*) CGAL ms/it is total / N: single iterations did not give the same bits.");
    }
    if args.json {
        println!();
        for r in &rows {
            let v = serde_json::json!({
                "mesh": r.mesh, "vertices": r.vertices, "edit": r.edit,
                "cgal_algorithm": args.algorithm, "alpha": alpha, "solver": json,
                "iterations": args.iterations, "start": r.start,
                "note": r.note,
                "energy_ours": r.energy_ours, "energy_cgal": r.energy_cgal,
                "energy_rel_diff": (r.energy_cgal - r.energy_ours) / r.energy_ours,
                "rms_over_diag": r.rms_over_diag, "max_over_diag": r.max_over_diag,
                "cgal_ms_per_iteration": r.cgal_ms, "cgal_ms_is_median": r.cgal_median,
                "ours_ms_per_iteration": r.ours_ms, "ours_threads": threads,
                "cgal_preprocess_ms": r.cgal_preprocess_ms, "ours_setup_ms": r.ours_setup_ms,
            });
            println!("{v}");
        }
    }
    if remove {
        let _ = std::fs::remove_dir_all(&dir);
    }
}

fn print_row(r: &Row) {
    if r.note.is_some() {
        println!(
            "| {} | {} | {} | {} | – | – | – | – | – | – | – | – | – | – |",
            r.mesh, r.vertices, r.edit, r.start
        );
        return;
    }
    println!(
        "| {} | {} | {} | {} | {:.6e} | {:.6e} | {:+.2e} | {:.2e} | {:.2e} | {:.2}{} | {:.2} | {:.2} | {:.0} | {:.0} |",
        r.mesh,
        r.vertices,
        r.edit,
        r.start,
        r.energy_ours,
        r.energy_cgal,
        (r.energy_cgal - r.energy_ours) / r.energy_ours,
        r.rms_over_diag,
        r.max_over_diag,
        r.cgal_ms,
        if r.cgal_median { "" } else { "*" },
        r.ours_ms,
        r.cgal_ms / r.ours_ms,
        r.cgal_preprocess_ms,
        r.ours_setup_ms,
    );
}
