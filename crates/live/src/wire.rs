//! A flat encoding of [`Command`]s and [`Event`]s for `postMessage`: a small JSON header
//! plus one `f64` and one `u32` array, which a Web Worker can transfer without copying.
//!
//! Every float travels in `f64s` (bit-exact); the header holds only kinds, counts,
//! epochs and messages. Decoding checks every count against the arrays (a value left
//! over is an error too) and never panics.

use cactus_arap::{
    ConstraintSet, EnergyKind, Handle, Init, IterationStats, Method, RigidTransform, RunOptions,
    SolverOptions, StopKind, WeightKind,
};
use serde_json::{Value, json};

use crate::message::{Command, Event, MeshData, Progress, Ready, Setup};

/// One encoded message.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Wire {
    /// JSON header: `{"kind": …, counts…}`.
    pub meta: String,
    /// Every float of the message, in a fixed order per kind.
    pub f64s: Vec<f64>,
    /// Every index of the message, in a fixed order per kind.
    pub u32s: Vec<u32>,
}

/// Floats of a progress event before its energies: the last iteration's statistics and the
/// relative gradient.
const PROGRESS_STATS: usize = 7;

/// Floats per encoded rigid transform: 9 rotation, 3 translation, 1 has-pivot flag,
/// 3 pivot.
const TRANSFORM_LEN: usize = 16;

impl Wire {
    /// Encodes a command.
    pub fn from_command(command: &Command) -> Self {
        let mut w = Wire::default();
        let meta = match command {
            Command::Mesh(m) => {
                put_points(&mut w.f64s, &m.rest_pos);
                w.u32s.extend(m.triangles.iter().flatten());
                json!({
                    "kind": "mesh",
                    "mesh_id": m.mesh_id,
                    "vertices": m.rest_pos.len(),
                    "triangles": m.triangles.len(),
                })
            }
            Command::Setup(s) => {
                put_points(&mut w.f64s, &s.cur_pos);
                w.f64s.push(s.run.tolerance);
                w.f64s.push(s.options.smoothness);
                for h in &s.constraints.handles {
                    put_transform(&mut w.f64s, &h.transform);
                }
                w.u32s.extend(&s.constraints.static_vertices);
                for h in &s.constraints.handles {
                    w.u32s.extend(&h.vertices);
                }
                json!({
                    "kind": "setup",
                    "epoch": s.epoch,
                    "mesh_id": s.mesh_id,
                    "vertices": s.cur_pos.len(),
                    "static": s.constraints.static_vertices.len(),
                    "handles": s.constraints.handles.iter().map(|h| h.vertices.len()).collect::<Vec<_>>(),
                    "energy": s.options.energy,
                    "weights": s.options.weights,
                    "init": s.run.init,
                    "method": s.options.method,
                    "history": s.options.history,
                    "stop": s.run.stop,
                    "max_iterations": s.run.max_iterations,
                })
            }
            Command::Transforms(ts) => {
                for t in ts {
                    put_transform(&mut w.f64s, t);
                }
                json!({"kind": "transforms", "count": ts.len()})
            }
            Command::Positions { epoch, positions } => {
                put_points(&mut w.f64s, positions);
                json!({"kind": "positions", "epoch": epoch})
            }
            Command::Pose {
                epoch,
                positions,
                transforms,
            } => {
                for t in transforms {
                    put_transform(&mut w.f64s, t);
                }
                put_points(&mut w.f64s, positions);
                json!({
                    "kind": "pose",
                    "epoch": epoch,
                    "count": transforms.len(),
                    "vertices": positions.len(),
                })
            }
            Command::Initialise { epoch, init } => {
                json!({"kind": "initialise", "epoch": epoch, "init": init})
            }
            Command::Limits {
                stop,
                max_iterations,
                tolerance,
            } => {
                w.f64s.push(*tolerance);
                json!({"kind": "limits", "stop": stop, "max_iterations": max_iterations})
            }
            Command::Smoothness(alpha) => {
                w.f64s.push(*alpha);
                json!({"kind": "smoothness"})
            }
            Command::Drag(on) => json!({"kind": "drag", "on": on}),
            Command::Clear => json!({"kind": "clear"}),
            Command::Ack => json!({"kind": "ack"}),
        };
        w.meta = meta.to_string();
        w
    }

    /// Decodes a command; errors name what is inconsistent.
    pub fn to_command(&self) -> Result<Command, String> {
        let meta: Value =
            serde_json::from_str(&self.meta).map_err(|e| format!("bad message header: {e}"))?;
        let mut f = Reader::new(&self.f64s);
        let mut u = Reader::new(&self.u32s);
        let command = match kind(&meta)? {
            "mesh" => {
                let n3 = triple(count(&meta, "vertices")?, "vertices")?;
                let m3 = triple(count(&meta, "triangles")?, "triangles")?;
                Command::Mesh(Box::new(MeshData {
                    mesh_id: id_field(&meta, "mesh_id")?,
                    rest_pos: points(f.take(n3)?, "mesh")?,
                    triangles: u.take(m3)?.as_chunks::<3>().0.to_vec(),
                }))
            }
            "setup" => {
                let n = count(&meta, "vertices")?;
                let k = count(&meta, "static")?;
                let handle_lens: Vec<usize> = meta
                    .get("handles")
                    .and_then(Value::as_array)
                    .ok_or("setup without handle sizes")?
                    .iter()
                    .map(|v| v.as_u64().map(|x| x as usize).ok_or("bad handle size"))
                    .collect::<Result<_, _>>()?;
                let n3 = triple(n, "vertices")?;
                let cur_pos = points(f.take(n3)?, "setup")?;
                let tolerance = f.one()?;
                let smoothness = f.one()?;
                let mut transforms = Vec::with_capacity(handle_lens.len());
                for _ in &handle_lens {
                    transforms.push(transform(f.take(TRANSFORM_LEN)?));
                }
                let static_vertices = u.take(k)?.to_vec();
                let mut handles = Vec::with_capacity(handle_lens.len());
                for (len, transform) in handle_lens.iter().zip(transforms) {
                    handles.push(Handle {
                        vertices: u.take(*len)?.to_vec(),
                        transform,
                    });
                }
                let options = SolverOptions {
                    energy: enum_field::<EnergyKind>(&meta, "energy")?,
                    weights: enum_field::<WeightKind>(&meta, "weights")?,
                    smoothness,
                    method: enum_field::<Method>(&meta, "method")?,
                    history: count(&meta, "history")?,
                };
                let run = RunOptions {
                    init: enum_field::<Init>(&meta, "init")?,
                    stop: enum_field::<StopKind>(&meta, "stop")?,
                    max_iterations: count(&meta, "max_iterations")?,
                    tolerance,
                };
                Command::Setup(Box::new(Setup {
                    epoch: epoch(&meta)?,
                    mesh_id: id_field(&meta, "mesh_id")?,
                    constraints: ConstraintSet {
                        static_vertices,
                        handles,
                    },
                    options,
                    run,
                    cur_pos,
                }))
            }
            "transforms" => {
                let c = count(&meta, "count")?;
                let mut ts = Vec::with_capacity(c.min(self.f64s.len()));
                for _ in 0..c {
                    ts.push(transform(f.take(TRANSFORM_LEN)?));
                }
                Command::Transforms(ts)
            }
            "positions" => Command::Positions {
                epoch: epoch(&meta)?,
                positions: points(f.rest(), "positions")?,
            },
            "pose" => {
                let c = count(&meta, "count")?;
                let mut transforms = Vec::with_capacity(c.min(self.f64s.len()));
                for _ in 0..c {
                    transforms.push(transform(f.take(TRANSFORM_LEN)?));
                }
                let n3 = triple(count(&meta, "vertices")?, "vertices")?;
                let positions = points(f.take(n3)?, "pose")?;
                Command::Pose {
                    epoch: epoch(&meta)?,
                    positions,
                    transforms,
                }
            }
            "initialise" => Command::Initialise {
                epoch: epoch(&meta)?,
                init: enum_field::<Init>(&meta, "init")?,
            },
            "limits" => Command::Limits {
                stop: enum_field::<StopKind>(&meta, "stop")?,
                max_iterations: count(&meta, "max_iterations")?,
                tolerance: f.one()?,
            },
            "smoothness" => Command::Smoothness(f.one()?),
            "drag" => Command::Drag(flag(&meta, "on")?),
            "clear" => Command::Clear,
            "ack" => Command::Ack,
            other => return Err(format!("unknown command `{}`", one_line(other))),
        };
        // Values the header does not account for mean a corrupt message.
        f.finish(kind(&meta)?)?;
        u.finish(kind(&meta)?)?;
        Ok(command)
    }

    /// Encodes an event.
    pub fn from_event(event: &Event) -> Self {
        let mut w = Wire::default();
        let meta = match event {
            Event::Ready(r) => {
                w.f64s.extend([r.setup_ms, r.factor_ms]);
                for &(len, first) in &r.unconstrained {
                    w.u32s.extend([len as u32, first]);
                }
                json!({"kind": "ready", "epoch": r.epoch, "free": r.free_vertices})
            }
            Event::Failed { epoch, message } => {
                json!({"kind": "failed", "epoch": epoch, "message": message})
            }
            Event::Progress(p) => {
                let s = &p.last;
                w.f64s.extend([
                    s.energy_before,
                    s.energy,
                    s.rms_edge_error,
                    s.ms,
                    s.gradient_before,
                    s.gradient_norm,
                    p.relative_gradient,
                ]);
                w.f64s.extend(&p.energies);
                put_points(&mut w.f64s, &p.positions);
                json!({
                    "kind": "progress",
                    "epoch": p.epoch,
                    "commands": p.commands,
                    "started": p.episode_started,
                    "episode_iterations": p.episode_iterations,
                    "converged": p.converged,
                    "capped": p.capped,
                    "accelerated": s.accelerated,
                    "energies": p.energies.len(),
                })
            }
        };
        w.meta = meta.to_string();
        w
    }

    /// Decodes an event; errors name what is inconsistent.
    pub fn to_event(&self) -> Result<Event, String> {
        let meta: Value =
            serde_json::from_str(&self.meta).map_err(|e| format!("bad message header: {e}"))?;
        let mut f = Reader::new(&self.f64s);
        let event = match kind(&meta)? {
            "ready" => {
                let [setup_ms, factor_ms] = [f.one()?, f.one()?];
                if !self.u32s.len().is_multiple_of(2) {
                    return Err(format!(
                        "ready: {} indices are not (count, first vertex) pairs",
                        self.u32s.len()
                    ));
                }
                Event::Ready(Ready {
                    epoch: epoch(&meta)?,
                    setup_ms,
                    factor_ms,
                    free_vertices: count(&meta, "free")?,
                    unconstrained: self
                        .u32s
                        .as_chunks::<2>()
                        .0
                        .iter()
                        .map(|c| (c[0] as usize, c[1]))
                        .collect(),
                })
            }
            "failed" => Event::Failed {
                epoch: epoch(&meta)?,
                message: meta
                    .get("message")
                    .and_then(Value::as_str)
                    .unwrap_or("unknown solver failure")
                    .to_string(),
            },
            "progress" => {
                let s = f.take(PROGRESS_STATS)?;
                let last = IterationStats {
                    energy_before: s[0],
                    energy: s[1],
                    rms_edge_error: s[2],
                    ms: s[3],
                    gradient_before: s[4],
                    gradient_norm: s[5],
                    accelerated: flag(&meta, "accelerated")?,
                };
                let relative_gradient = s[6];
                let energies = f.take(count(&meta, "energies")?)?.to_vec();
                Event::Progress(Box::new(Progress {
                    epoch: epoch(&meta)?,
                    commands: id_field(&meta, "commands")?,
                    episode_started: flag(&meta, "started")?,
                    energies,
                    last,
                    episode_iterations: count(&meta, "episode_iterations")?,
                    converged: flag(&meta, "converged")?,
                    capped: flag(&meta, "capped")?,
                    relative_gradient,
                    positions: points(f.rest(), "progress")?,
                }))
            }
            other => return Err(format!("unknown event `{}`", one_line(other))),
        };
        f.finish(kind(&meta)?)?;
        if !matches!(event, Event::Ready(_)) && !self.u32s.is_empty() {
            return Err(format!(
                "{} with {} indices left over",
                kind(&meta)?,
                self.u32s.len()
            ));
        }
        Ok(event)
    }
}

/// Reads consecutive slices of an array, failing (not panicking) past its end.
struct Reader<'a, T> {
    data: &'a [T],
    at: usize,
}

impl<'a, T: Copy> Reader<'a, T> {
    fn new(data: &'a [T]) -> Self {
        Self { data, at: 0 }
    }

    fn take(&mut self, len: usize) -> Result<&'a [T], String> {
        let end = self
            .at
            .checked_add(len)
            .filter(|&e| e <= self.data.len())
            .ok_or_else(|| {
                format!(
                    "message too short: needs {len} more values at {}, has {}",
                    self.at,
                    self.data.len()
                )
            })?;
        let out = &self.data[self.at..end];
        self.at = end;
        Ok(out)
    }

    fn one(&mut self) -> Result<T, String> {
        Ok(self.take(1)?[0])
    }

    fn rest(&mut self) -> &'a [T] {
        let out = &self.data[self.at..];
        self.at = self.data.len();
        out
    }

    /// Fails when values are left over after the message `what` was read.
    fn finish(&self, what: &str) -> Result<(), String> {
        match self.data.len() - self.at {
            0 => Ok(()),
            left => Err(format!("{what} with {left} values left over")),
        }
    }
}

/// `3 · count`, or an error naming the count when that overflows (a corrupt header).
fn triple(count: usize, what: &str) -> Result<usize, String> {
    count
        .checked_mul(3)
        .ok_or_else(|| format!("{what}: count {count} is too large"))
}

fn put_points(out: &mut Vec<f64>, points: &[[f64; 3]]) {
    out.extend(points.iter().flatten());
}

/// `flat` as points, failing (for the message `what`) unless it holds whole ones.
fn points(flat: &[f64], what: &str) -> Result<Vec<[f64; 3]>, String> {
    match flat.as_chunks::<3>() {
        (whole, []) => Ok(whole.to_vec()),
        _ => Err(format!(
            "{what}: {} floats are not a whole number of points",
            flat.len()
        )),
    }
}

fn put_transform(out: &mut Vec<f64>, t: &RigidTransform) {
    out.extend(t.rotation.iter().flatten());
    out.extend(t.translation);
    out.push(if t.pivot.is_some() { 1.0 } else { 0.0 });
    out.extend(t.pivot.unwrap_or([0.0; 3]));
}

fn transform(f: &[f64]) -> RigidTransform {
    RigidTransform {
        rotation: [[f[0], f[1], f[2]], [f[3], f[4], f[5]], [f[6], f[7], f[8]]],
        translation: [f[9], f[10], f[11]],
        pivot: (f[12] != 0.0).then_some([f[13], f[14], f[15]]),
    }
}

fn kind(meta: &Value) -> Result<&str, String> {
    meta.get("kind")
        .and_then(Value::as_str)
        .ok_or_else(|| "message without a kind".to_string())
}

fn count(meta: &Value, key: &str) -> Result<usize, String> {
    meta.get(key)
        .and_then(Value::as_u64)
        .and_then(|v| usize::try_from(v).ok())
        .ok_or_else(|| format!("message without `{key}`"))
}

fn id_field(meta: &Value, key: &str) -> Result<u64, String> {
    meta.get(key)
        .and_then(Value::as_u64)
        .ok_or_else(|| format!("message without `{key}`"))
}

fn epoch(meta: &Value) -> Result<u64, String> {
    meta.get("epoch")
        .and_then(Value::as_u64)
        .ok_or_else(|| "message without `epoch`".to_string())
}

fn flag(meta: &Value, key: &str) -> Result<bool, String> {
    meta.get(key)
        .and_then(Value::as_bool)
        .ok_or_else(|| format!("message without `{key}`"))
}

fn enum_field<T: serde::de::DeserializeOwned>(meta: &Value, key: &str) -> Result<T, String> {
    let v = meta
        .get(key)
        .ok_or_else(|| format!("message without `{key}`"))?;
    serde_json::from_value(v.clone())
        .map_err(|e| format!("bad `{key}`: {}", one_line(&e.to_string())))
}

/// `text` from a message, with control characters escaped so that an error quoting it
/// stays one line.
fn one_line(text: &str) -> String {
    text.chars()
        .map(|c| match c.is_control() {
            true => c.escape_default().to_string(),
            false => c.to_string(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Found by the `wire` fuzz target: values the header does not account for were
    /// dropped silently (a corrupt message decoded as a shorter one); now each is an
    /// error naming the message.
    #[test]
    fn values_left_over_are_refused() {
        let cases = [
            (
                Wire::from_command(&Command::Transforms(vec![RigidTransform::IDENTITY])),
                "transforms",
            ),
            (Wire::from_command(&Command::Smoothness(0.5)), "smoothness"),
            (Wire::from_command(&Command::Ack), "ack"),
            (
                Wire::from_command(&Command::Positions {
                    epoch: 1,
                    positions: vec![[1.0, 2.0, 3.0]],
                }),
                "positions",
            ),
        ];
        for (good, what) in cases {
            assert!(good.to_command().is_ok(), "{what}");
            let mut extra_float = good.clone();
            extra_float.f64s.push(7.0);
            let mut extra_index = good.clone();
            extra_index.u32s.push(7);
            for bad in [extra_float, extra_index] {
                let e = bad.to_command().expect_err(what);
                assert!(e.starts_with(what) && !e.contains('\n'), "{e}");
            }
        }
        let progress = Wire {
            meta: r#"{"kind":"progress","epoch":1,"commands":3,"started":true,"episode_iterations":1,"converged":false,"capped":false,"accelerated":false,"energies":0}"#.into(),
            f64s: vec![0.0; PROGRESS_STATS + 4],
            u32s: vec![],
        };
        let e = progress.to_event().expect_err("4 floats of positions");
        assert!(e.contains("not a whole number of points"), "{e}");
        let ready = Wire {
            meta: r#"{"kind":"ready","epoch":1,"free":3}"#.into(),
            f64s: vec![1.0, 2.0],
            u32s: vec![4, 0, 9],
        };
        let e = ready.to_event().expect_err("an odd number of indices");
        assert!(e.contains("pairs"), "{e}");
    }

    /// Found by the `wire` fuzz target: an unknown kind (or enum value) holding a
    /// newline was quoted as it is, and the error took several lines.
    #[test]
    fn an_error_quoting_the_message_is_one_line() {
        let kind = Wire {
            meta: r#"{"kind": "pro\ngress\u001b"}"#.into(),
            ..Wire::default()
        };
        let init = Wire {
            meta: r#"{"kind": "initialise", "epoch": 1, "init": "re\nst"}"#.into(),
            ..Wire::default()
        };
        for e in [
            kind.to_event().expect_err("unknown event"),
            kind.to_command().expect_err("unknown command"),
            init.to_command().expect_err("unknown init"),
        ] {
            assert!(!e.chars().any(char::is_control), "{e:?}");
            assert!(e.contains(r"\n"), "{e}");
        }
    }
}
