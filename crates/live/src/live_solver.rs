//! The live solver: applies [`Command`]s and runs warm-started iterations in budgeted
//! slices, reporting each slice as one [`Progress`] event.

use cactus_arap::{ArapSolver, RigidTransform, Stop, StopRule, relative_gradient};

use crate::message::{Command, Event, MeshData, Progress, Ready, Setup};

/// One factorized problem and the shape being iterated.
struct Problem {
    epoch: u64,
    solver: ArapSolver,
    /// n × 3 current shape (input numbering, model units).
    cur_pos: Vec<[f64; 3]>,
    /// Transforms received but not yet applied (only the latest counts).
    pending: Option<Vec<RigidTransform>>,
    /// The pending transforms continue a drag's edit ([`Command::Drag`]).
    pending_continues: bool,
    rule: StopRule,
    /// Gradient norm at the start of the current edit (0: not yet known): episodes that
    /// start before the last one stopped (the frames of a drag) keep it, raised to their
    /// own start if larger.
    gradient_ref: f64,
    episode_iterations: usize,
    /// The current episode has not been reported yet.
    episode_unreported: bool,
    /// How the current episode ended; `None` while it runs.
    stop: Option<Stop>,
}

/// Turns commands into progress; see the crate docs. Owns all its data (`Send`).
pub struct LiveSolver {
    /// The mesh setups solve on ([`Command::Mesh`]).
    mesh: Option<MeshData>,
    problem: Option<Problem>,
    /// Commands received so far, [`Command::Ack`] not counted ([`Progress::commands`]).
    received: u64,
    /// Transforms received since the current drag began; `None` outside a drag.
    drag_moves: Option<u64>,
    clock: fn() -> f64,
}

impl Default for LiveSolver {
    fn default() -> Self {
        Self::new()
    }
}

impl LiveSolver {
    /// An idle solver with no problem, timing with [`crate::now_ms`].
    pub fn new() -> Self {
        Self {
            mesh: None,
            problem: None,
            received: 0,
            drag_moves: None,
            clock: crate::now_ms,
        }
    }

    /// Counts `n` commands as received that were dropped unapplied because a later one
    /// made them moot (see [`crate::message::coalesce`]), so that
    /// [`Progress::commands`] still counts every command the sender sent.
    pub fn count_dropped(&mut self, n: usize) {
        self.received += n as u64;
    }

    /// Whether a gizmo drag is in progress ([`Command::Drag`]).
    pub fn dragging(&self) -> bool {
        self.drag_moves.is_some()
    }

    /// Whether [`LiveSolver::pump`] has nothing to do until the next command.
    pub fn is_idle(&self) -> bool {
        self.problem
            .as_ref()
            .is_none_or(|p| p.stop.is_some() && p.pending.is_none())
    }

    /// Applies one command. Setups answer at once with [`Event::Ready`] or
    /// [`Event::Failed`] (after the factorization, which may take a while); other
    /// commands answer only on failure.
    pub fn handle(&mut self, command: Command) -> Option<Event> {
        if !matches!(command, Command::Ack) {
            self.received += 1;
        }
        match command {
            Command::Mesh(mesh) => {
                self.problem = None;
                self.mesh = Some(*mesh);
                None
            }
            Command::Setup(setup) => Some(self.setup(*setup)),
            Command::Transforms(transforms) => {
                // The drag's first move is a new edit (if the solver had settled), the
                // others continue it.
                let continues = self.drag_moves.is_some_and(|m| m > 0);
                if let Some(m) = self.drag_moves.as_mut() {
                    *m += 1;
                }
                if let Some(p) = self.problem.as_mut() {
                    p.pending = Some(transforms);
                    p.pending_continues = continues;
                }
                None
            }
            Command::Drag(on) => {
                self.drag_moves = on.then_some(0);
                None
            }
            Command::Positions { epoch, positions } => {
                let p = self.problem.as_mut()?;
                p.epoch = epoch;
                if positions.len() != p.cur_pos.len() {
                    let message = format!(
                        "new shape has {} vertices, the problem {}",
                        positions.len(),
                        p.cur_pos.len()
                    );
                    self.problem = None;
                    return Some(Event::Failed { epoch, message });
                }
                if let Err(err) = p.solver.set_positions(&positions) {
                    // Idle until the next setup, as after every failure.
                    self.problem = None;
                    return Some(Event::Failed {
                        epoch,
                        message: format!("new shape: {err}"),
                    });
                }
                p.cur_pos = positions;
                p.start_episode(true);
                None
            }
            Command::Pose {
                epoch,
                positions,
                transforms,
            } => self.pose(epoch, positions, &transforms),
            Command::Initialise { epoch, init } => {
                let p = self.problem.as_mut()?;
                p.epoch = epoch;
                p.cur_pos = p.solver.init_positions(init);
                p.start_episode(true);
                None
            }
            Command::Limits {
                stop,
                max_iterations,
                tolerance,
            } => {
                if let Some(p) = self.problem.as_mut() {
                    p.rule.kind = stop;
                    p.rule.max_iterations = max_iterations;
                    p.rule.tolerance = tolerance;
                    p.stop = None;
                }
                None
            }
            Command::Smoothness(alpha) => {
                let p = self.problem.as_mut()?;
                if let Err(err) = p.solver.set_smoothness(alpha) {
                    // The problem stays as it was: the value was refused before any change.
                    return Some(Event::Failed {
                        epoch: p.epoch,
                        message: format!("smoothness: {err}"),
                    });
                }
                p.rule.rotations_guard = StopRule::needs_rotations_guard(p.solver.options());
                p.start_episode(true);
                None
            }
            Command::Clear => {
                self.problem = None;
                None
            }
            Command::Ack => None,
        }
    }

    /// [`Command::Pose`]: the shape and transforms as given, and no iterations until the
    /// next change. Failures leave the solver idle until the next setup.
    fn pose(
        &mut self,
        epoch: u64,
        positions: Vec<[f64; 3]>,
        transforms: &[RigidTransform],
    ) -> Option<Event> {
        let p = self.problem.as_mut()?;
        p.epoch = epoch;
        let result = if positions.len() != p.cur_pos.len() {
            Err(format!(
                "restored shape has {} vertices, the problem {}",
                positions.len(),
                p.cur_pos.len()
            ))
        } else {
            p.solver
                .set_handle_transforms(transforms)
                .and_then(|()| p.solver.set_positions(&positions))
                .map_err(|err| format!("restored pose: {err}"))
        };
        if let Err(message) = result {
            self.problem = None;
            return Some(Event::Failed { epoch, message });
        }
        p.cur_pos = positions;
        p.pending = None;
        p.pending_continues = false;
        p.start_episode(true);
        // Held, not iterated: the next transforms start a new edit from this shape.
        p.stop = Some(Stop::Converged);
        p.episode_unreported = false;
        None
    }

    fn setup(&mut self, setup: Setup) -> Event {
        self.problem = None;
        let Setup {
            epoch,
            mesh_id,
            constraints,
            options,
            run,
            cur_pos,
        } = setup;
        let Some(mesh) = self.mesh.as_ref().filter(|m| m.mesh_id == mesh_id) else {
            return Event::Failed {
                epoch,
                message: format!(
                    "solver: no mesh {mesh_id} (it was not sent, or a later one replaced it)"
                ),
            };
        };
        let (rest_pos, triangles) = (&mesh.rest_pos, &mesh.triangles);
        // Checked before the (possibly long) factorization it would waste.
        if let Some(v) = cur_pos
            .iter()
            .position(|p| !p.iter().all(|x| x.is_finite()))
        {
            return Event::Failed {
                epoch,
                message: format!("starting shape: vertex {v} is NaN or infinite"),
            };
        }
        if cur_pos.len() != rest_pos.len() {
            return Event::Failed {
                epoch,
                message: format!(
                    "starting shape has {} vertices, the mesh {}",
                    cur_pos.len(),
                    rest_pos.len()
                ),
            };
        }
        if let Err(err) = run.validate() {
            return Event::Failed {
                epoch,
                message: format!("solver: {err}"),
            };
        }
        let started = (self.clock)();
        let mut solver = match ArapSolver::new(rest_pos, triangles, &constraints, &options) {
            Ok(solver) => solver,
            Err(err) => {
                return Event::Failed {
                    epoch,
                    message: format!("solver: {err}"),
                };
            }
        };
        solver.set_clock(self.clock);
        let factor_ms = (self.clock)() - started;
        if let Err(err) = solver.set_positions(&cur_pos) {
            return Event::Failed {
                epoch,
                message: format!("starting shape: {err}"),
            };
        }
        let ready = Ready {
            epoch,
            setup_ms: solver.setup_ms(),
            factor_ms,
            free_vertices: solver.free_vertex_count(),
            unconstrained: solver
                .unconstrained_components()
                .iter()
                .map(|c| (c.vertices.len(), c.vertices.first().copied().unwrap_or(0)))
                .collect(),
        };
        let rule = StopRule::for_run(&run, &options).with_energy_floor(solver.energy_floor());
        let mut problem = Problem {
            epoch,
            solver,
            cur_pos,
            pending: None,
            pending_continues: false,
            rule,
            gradient_ref: 0.0,
            episode_iterations: 0,
            episode_unreported: true,
            stop: None,
        };
        problem.start_episode(true);
        self.problem = Some(problem);
        Event::Ready(ready)
    }

    /// Applies the latest transforms, then runs iterations until the episode converges
    /// or `budget_ms` has passed (at least one iteration). Returns `None` when idle.
    pub fn pump(&mut self, budget_ms: f64) -> Option<Event> {
        let clock = self.clock;
        let commands = self.received;
        let p = self.problem.as_mut()?;
        if let Some(transforms) = p.pending.take() {
            if let Err(err) = p.solver.set_handle_transforms(&transforms) {
                p.stop = Some(Stop::Converged);
                return Some(Event::Failed {
                    epoch: p.epoch,
                    message: format!("handle: {err}"),
                });
            }
            // A new edit unless the last episode was still running or a drag goes on.
            let new_edit = p.stop.is_some() && !std::mem::take(&mut p.pending_continues);
            p.start_episode(new_edit);
        }
        if p.stop.is_some() {
            return None;
        }
        let started = clock();
        let episode_started = std::mem::take(&mut p.episode_unreported);
        let mut energies = Vec::new();
        let last = loop {
            let stats = match p.solver.iterate() {
                Ok(stats) => stats,
                Err(err) => {
                    p.stop = Some(Stop::Converged);
                    // An overflow: the solver's positions stay finite, and the editor
                    // shows the message.
                    return Some(Event::Failed {
                        epoch: p.epoch,
                        message: format!("solver step: {err}"),
                    });
                }
            };
            if p.episode_iterations == 0 {
                energies.push(stats.energy_before);
                p.gradient_ref = p.gradient_ref.max(stats.gradient_before);
            }
            p.episode_iterations += 1;
            energies.push(stats.energy);
            p.stop = p.rule.check(p.episode_iterations, &stats, p.gradient_ref);
            if p.stop.is_some() {
                break stats;
            }
            if clock() - started >= budget_ms {
                break stats;
            }
        };
        // The shape is read out once per slice, not per iteration.
        if let Err(err) = p.solver.positions_into(&mut p.cur_pos) {
            p.stop = Some(Stop::Converged);
            return Some(Event::Failed {
                epoch: p.epoch,
                message: format!("solver shape: {err}"),
            });
        }
        Some(Event::Progress(Box::new(Progress {
            epoch: p.epoch,
            commands,
            episode_started,
            energies,
            last,
            episode_iterations: p.episode_iterations,
            converged: p.stop == Some(Stop::Converged),
            capped: p.stop == Some(Stop::MaxIterations),
            // At the energy floor (a rigid pose) both gradients are rounding noise, and
            // so is their ratio (300 on the bar demo at rest): the shape is at its minimum.
            relative_gradient: if last.energy <= p.rule.energy_floor {
                0.0
            } else {
                relative_gradient(last.gradient_norm, p.gradient_ref)
            },
            positions: p.cur_pos.clone(),
        })))
    }
}

impl Problem {
    /// Starts an episode; `new_edit` also forgets the gradient reference.
    fn start_episode(&mut self, new_edit: bool) {
        self.episode_iterations = 0;
        self.episode_unreported = true;
        self.stop = None;
        if new_edit {
            self.gradient_ref = 0.0;
        }
    }
}
