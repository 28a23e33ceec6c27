//! SCENE.json: the constraints and solver settings of one deformation, as saved and loaded
//! by the editor and read by `cactus deform`.
//!
//! ```json
//! {
//!   "static": [0, 1, 2],
//!   "handles": [
//!     {"vertices": [10, 11, 12], "translation": [0.0, 0.5, 0.0],
//!      "rotation": {"axis": [0, 0, 1], "degrees": 30}, "pivot": [0, 1, 0]}
//!   ],
//!   "solver": {"energy": "spokes", "smoothness": 0.02, "weights": "cotan-clamped", "init": "rest",
//!              "method": "anderson", "history": 6, "max_iterations": 10000,
//!              "stop": "gradient", "tolerance": 1e-3}
//! }
//! ```
//! Defaults: `static` and `handles` empty; a handle's `translation` is zero, `rotation`
//! the identity, `pivot` the centroid of its rest positions; `solver` fields as in
//! [`SolverOptions::default`] and [`RunOptions::default`] (spokes, 0.02, cotan-clamped,
//! rest, anderson, 6, 10 000,
//! gradient, and the rule's default tolerance: 1e-3 for `gradient`, 1e-6 for
//! `energy-change`). A rotation is
//! `{"axis": [x, y, z], "degrees": d}` or `{"quaternion": [w, x, y, z]}` on input; it is
//! always written as axis + degrees. Unknown fields are errors (they are usually typos).

use serde::{Deserialize, Serialize};

use crate::constraints::{ConstraintSet, Handle};
use crate::error::ArapError;
use crate::options::{EnergyKind, Init, Method, RunOptions, SolverOptions, StopKind, WeightKind};
use crate::transform::RigidTransform;

/// A handle rotation as written in SCENE.json.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rotation {
    /// Rotation axis (any non-zero length), with `degrees`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<[f64; 3]>,
    /// Rotation angle in degrees about `axis`, right-hand rule.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub degrees: Option<f64>,
    /// Alternative input form: unit quaternion `[w, x, y, z]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quaternion: Option<[f64; 4]>,
}

/// One handle of a scene.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneHandle {
    /// Vertex indices of the group.
    pub vertices: Vec<u32>,
    /// Translation in model units; default zero.
    #[serde(default)]
    pub translation: [f64; 3],
    /// Rotation about the pivot; default identity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<Rotation>,
    /// Rotation centre in rest space; default the centroid of the rest positions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pivot: Option<[f64; 3]>,
}

/// Solver settings of a scene; every field is optional.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSolver {
    /// `"spokes"` (default), `"spokes-and-rims"` or `"smooth-rotations"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy: Option<EnergyKind>,
    /// Bending stiffness `α` of `"smooth-rotations"` (finite, ≥ 0); default 0.02.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub smoothness: Option<f64>,
    /// `"cotan"`, `"cotan-clamped"` (default), `"cotan-angle-clamped"` (CGAL's) or
    /// `"uniform"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights: Option<WeightKind>,
    /// `"rest"` (default) or `"laplacian"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub init: Option<Init>,
    /// `"anderson"` (default), `"multilevel"` or `"local-global"` (the paper's plain
    /// iteration).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<Method>,
    /// History length of `"anderson"` (1 to 16); default 6.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub history: Option<usize>,
    /// Iteration cap (a safety limit); default 10 000.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_iterations: Option<usize>,
    /// Stopping rule: `"gradient"` (default: relative gradient norm ≤ tolerance) or
    /// `"energy-change"` (relative energy change of one iteration ≤ tolerance).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop: Option<StopKind>,
    /// Tolerance of the stopping rule; default 1e-3 for `"gradient"`, 1e-6 for
    /// `"energy-change"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
}

/// A whole SCENE.json document.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Static anchors (held at rest).
    #[serde(rename = "static", default)]
    pub static_vertices: Vec<u32>,
    /// Handles, in order.
    #[serde(default)]
    pub handles: Vec<SceneHandle>,
    /// Solver settings.
    #[serde(default)]
    pub solver: SceneSolver,
}

impl Rotation {
    /// The rotation matrix (row-major). `handle` is only used for the error.
    pub fn matrix(&self, handle: usize) -> Result<[[f64; 3]; 3], ArapError> {
        let bad = |detail: &str| ArapError::NotARotation {
            handle,
            detail: detail.to_string(),
        };
        match (self.axis, self.degrees, self.quaternion) {
            (Some(axis), Some(deg), None) => {
                if !(axis.iter().all(|x| x.is_finite()) && deg.is_finite()) {
                    return Err(ArapError::NonFiniteTarget { handle });
                }
                RigidTransform::rotation_from_axis_degrees(rescaled(axis), deg)
                    .ok_or_else(|| bad("the axis has zero length"))
            }
            (None, None, Some(q)) => {
                if !q.iter().all(|x| x.is_finite()) {
                    return Err(ArapError::NonFiniteTarget { handle });
                }
                RigidTransform::rotation_from_quaternion(rescaled(q))
                    .ok_or_else(|| bad("the quaternion is zero"))
            }
            _ => Err(bad(
                "give either \"axis\" and \"degrees\", or \"quaternion\" [w, x, y, z]",
            )),
        }
    }

    /// Axis + degrees form of a rotation matrix.
    pub fn from_matrix(m: &[[f64; 3]; 3]) -> Self {
        let (axis, degrees) = RigidTransform::axis_degrees(m);
        Self {
            axis: Some(axis),
            degrees: Some(degrees),
            quaternion: None,
        }
    }
}

/// `v` divided by its largest magnitude (when that is finite and not zero), so that the
/// squares of a normalisation neither overflow (an axis of 1e200) nor lose precision
/// to underflow (1e-160 gave a matrix 2e-5 off orthonormal). The direction is the same.
fn rescaled<const N: usize>(v: [f64; N]) -> [f64; N] {
    let largest = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if largest > 0.0 && largest.is_finite() {
        v.map(|x| x / largest)
    } else {
        v
    }
}

impl Scene {
    /// Parses SCENE.json. Syntax and type errors carry serde_json's 1-based line and column.
    pub fn from_json(text: &str) -> Result<Self, ArapError> {
        serde_json::from_str(text).map_err(|e| {
            let full = e.to_string();
            // serde_json appends " at line L column C"; the position is kept separately.
            let message = match full.rfind(" at line ") {
                Some(i) if e.line() > 0 => &full[..i],
                _ => &full,
            };
            // One line: control characters the document put in a key or a value (a
            // newline, a terminal escape) are shown escaped.
            let message = message
                .chars()
                .map(|c| match c.is_control() {
                    true => c.escape_default().to_string(),
                    false => c.to_string(),
                })
                .collect();
            ArapError::Scene {
                line: e.line(),
                column: e.column(),
                message,
            }
        })
    }

    /// Pretty-printed JSON (rotations as axis + degrees).
    pub fn to_json_pretty(&self) -> String {
        // Serialising plain data cannot fail; fall back to an empty object just in case.
        serde_json::to_string_pretty(&self.for_output()).unwrap_or_else(|_| "{}".to_string())
    }

    /// [`Scene::to_json_pretty`] on one line: the same document without the whitespace,
    /// for where many scenes are stored (the saved undo history).
    pub fn to_json(&self) -> String {
        serde_json::to_string(&self.for_output()).unwrap_or_else(|_| "{}".to_string())
    }

    /// The scene as written: quaternions turned into axis and degrees.
    fn for_output(&self) -> Scene {
        let mut s = self.clone();
        for h in &mut s.handles {
            if let Some(r) = &h.rotation
                && r.quaternion.is_some()
                && let Ok(m) = r.matrix(0)
            {
                h.rotation = Some(Rotation::from_matrix(&m));
            }
        }
        s
    }

    /// The constraint set of the scene.
    pub fn constraints(&self) -> Result<ConstraintSet, ArapError> {
        let mut handles = Vec::with_capacity(self.handles.len());
        for (i, h) in self.handles.iter().enumerate() {
            let rotation = match &h.rotation {
                Some(r) => r.matrix(i)?,
                None => RigidTransform::IDENTITY.rotation,
            };
            handles.push(Handle {
                vertices: h.vertices.clone(),
                transform: RigidTransform {
                    rotation,
                    translation: h.translation,
                    pivot: h.pivot,
                },
            });
        }
        Ok(ConstraintSet {
            static_vertices: self.static_vertices.clone(),
            handles,
        })
    }

    /// Solver options with the scene's overrides applied to the defaults.
    pub fn solver_options(&self) -> SolverOptions {
        let d = SolverOptions::default();
        let s = &self.solver;
        SolverOptions {
            energy: s.energy.unwrap_or(d.energy),
            weights: s.weights.unwrap_or(d.weights),
            smoothness: s.smoothness.unwrap_or(d.smoothness),
            method: s.method.unwrap_or(d.method),
            history: s.history.unwrap_or(d.history),
        }
    }

    /// Run options with the scene's overrides applied to the defaults (the tolerance's
    /// default is the chosen rule's).
    pub fn run_options(&self) -> RunOptions {
        let d = RunOptions::default();
        let s = &self.solver;
        let stop = s.stop.unwrap_or(d.stop);
        RunOptions {
            init: s.init.unwrap_or(d.init),
            max_iterations: s.max_iterations.unwrap_or(d.max_iterations),
            stop,
            tolerance: s.tolerance.unwrap_or(stop.default_tolerance()),
        }
    }

    /// A scene from a constraint set and options (every solver field written out).
    pub fn from_parts(
        constraints: &ConstraintSet,
        options: &SolverOptions,
        run: &RunOptions,
    ) -> Self {
        Self {
            static_vertices: constraints.static_vertices.clone(),
            handles: constraints
                .handles
                .iter()
                .map(|h| SceneHandle {
                    vertices: h.vertices.clone(),
                    translation: h.transform.translation,
                    rotation: Some(Rotation::from_matrix(&h.transform.rotation)),
                    pivot: h.transform.pivot,
                })
                .collect(),
            solver: SceneSolver {
                energy: Some(options.energy),
                smoothness: Some(options.smoothness),
                weights: Some(options.weights),
                init: Some(run.init),
                method: Some(options.method),
                history: Some(options.history),
                max_iterations: Some(run.max_iterations),
                stop: Some(run.stop),
                tolerance: Some(run.tolerance),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Found while writing the `scene` fuzz target: an axis of 1e-160 (or a quaternion
    /// of 1e-170) lost precision to underflow when normalised and gave a matrix that is
    /// not a rotation, which the scene accepted and the solver refused; an axis of
    /// 1e200 overflowed and was called "zero length". Any finite non-zero size works.
    #[test]
    fn axes_and_quaternions_of_any_size_give_proper_rotations() {
        let unit = Rotation {
            axis: Some([1.0, 0.0, 0.0]),
            degrees: Some(90.0),
            quaternion: None,
        }
        .matrix(0)
        .expect("a rotation");
        for scale in [1e-300, 1e-160, 1e-3, 1e200, f64::MAX] {
            let axis = Rotation {
                axis: Some([scale, 0.0, 0.0]),
                degrees: Some(90.0),
                quaternion: None,
            };
            let q = std::f64::consts::FRAC_1_SQRT_2 * scale;
            let quaternion = Rotation {
                axis: None,
                degrees: None,
                quaternion: Some([q, q, 0.0, 0.0]),
            };
            for r in [axis, quaternion] {
                let m = r.matrix(0).unwrap_or_else(|e| panic!("{r:?}: {e}"));
                let t = RigidTransform {
                    rotation: m,
                    ..RigidTransform::IDENTITY
                };
                assert_eq!(t.check(), Ok(()), "{r:?}");
                for (a, b) in m.iter().flatten().zip(unit.iter().flatten()) {
                    assert!((a - b).abs() < 1e-15, "{r:?}: {m:?}");
                }
            }
        }
        let zero = Rotation {
            axis: Some([0.0; 3]),
            degrees: Some(90.0),
            quaternion: None,
        };
        assert!(matches!(
            zero.matrix(0),
            Err(ArapError::NotARotation { .. })
        ));
    }

    /// Found by the `scene` fuzz target: serde_json quotes an unknown key as it is, so
    /// a key holding a newline (or a terminal escape) broke the one-line message.
    #[test]
    fn an_error_is_one_line_whatever_the_keys_hold() {
        let e = Scene::from_json(r#"{"st\natic\u001b[2J": []}"#).expect_err("unknown field");
        let msg = e.to_string();
        assert!(
            msg.contains("unknown field") && msg.contains(r"st\natic\u{1b}[2J"),
            "{msg}"
        );
        assert!(!msg.chars().any(char::is_control), "{msg:?}");
    }

    /// Found by the `scene` fuzz target: a scene written by the editor read back 1 ulp
    /// off (serde_json's default float parser; 0.9486832980505139 came back as
    /// 0.948683298050514), so a saved or restored scene was not the one saved.
    #[test]
    fn written_numbers_read_back_bit_for_bit() {
        let axis = [0.0, 0.316227766016838, 0.9486832980505139];
        let mut scene = Scene::from_json(r#"{"handles": [{"vertices": [3]}]}"#).expect("scene");
        let mut x = 0.1f64;
        for _ in 0..2000 {
            // Numbers of every magnitude, with 15 to 17 significant digits.
            x = (x * 1.357_913_579_135_791 + 0.377).fract()
                * 10f64.powi((x * 1e4) as i32 % 40 - 20);
            scene.handles.push(SceneHandle {
                vertices: vec![1],
                translation: [x, -x / 3.0, x * 7.0],
                rotation: Some(Rotation {
                    axis: Some(axis),
                    degrees: Some(x),
                    quaternion: None,
                }),
                pivot: Some([x + 1.0, x.sqrt(), x.exp_m1()]),
            });
        }
        let back = Scene::from_json(&scene.to_json_pretty()).expect("our own scene");
        let bits = |s: &Scene| -> Vec<u64> {
            s.handles
                .iter()
                .flat_map(|h| {
                    let r = h.rotation.clone().unwrap_or_default();
                    h.translation
                        .into_iter()
                        .chain(h.pivot.unwrap_or_default())
                        .chain(r.axis.unwrap_or_default())
                        .chain(r.degrees)
                })
                .map(f64::to_bits)
                .collect()
        };
        assert_eq!(bits(&back), bits(&scene));
    }
}
