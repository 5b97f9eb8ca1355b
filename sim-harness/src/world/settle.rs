//! Stepping the world and settling a heap: at rest by speeds, still in place, or the cap.

use rapier3d::prelude::*;

use super::World;

/// Result of settling.
#[derive(Clone, Debug, PartialEq)]
pub struct Settled {
    /// Steps taken.
    pub steps: usize,
    /// True when every object came to rest before the cap.
    pub at_rest: bool,
    /// Ids of the objects above the rest speeds in the final window before the cap, sorted.
    pub moving: Vec<u32>,
    /// Ids of the objects that settled by the still-window rule (moving, but in place) and
    /// were put to sleep, sorted; empty when every object came to rest by its speeds.
    pub stilled: Vec<u32>,
}

/// The still-window rule's bookkeeping: each object's pose at the window's start, the largest
/// centre displacement and rotation since, and whether it moved above the rest speeds in the
/// window.
struct StillWindow {
    steps: usize,
    anchors: Vec<Isometry<Real>>,
    max_shift: Vec<f32>,
    max_turn: Vec<f32>,
    moved: Vec<bool>,
}

impl StillWindow {
    fn new(w: &World) -> Self {
        let mut s = Self {
            steps: 0,
            anchors: Vec::new(),
            max_shift: Vec::new(),
            max_turn: Vec::new(),
            moved: Vec::new(),
        };
        s.restart(w);
        s
    }

    fn restart(&mut self, w: &World) {
        self.steps = 0;
        self.anchors = w
            .objects
            .iter()
            .map(|(_, h)| {
                w.bodies
                    .get(*h)
                    .map_or(Isometry::identity(), |b| *b.position())
            })
            .collect();
        self.max_shift = vec![0.0; w.objects.len()];
        self.max_turn = vec![0.0; w.objects.len()];
        self.moved = vec![false; w.objects.len()];
    }

    /// Records one step; at the end of a window, the ids of the objects that moved but stayed
    /// in place when every object that moved did (else starts a new window).
    fn observe(&mut self, w: &World, moving: &[u32]) -> Option<Vec<u32>> {
        let window = w.params.still_window_steps;
        if window == 0 {
            return None;
        }
        for (k, (o, h)) in w.objects.iter().enumerate() {
            let (Some(b), Some(anchor)) = (w.bodies.get(*h), self.anchors.get(k)) else {
                continue;
            };
            let p = b.position();
            let shift = (p.translation.vector - anchor.translation.vector).norm();
            let turn = (anchor.rotation.inverse() * p.rotation).angle();
            self.max_shift[k] = self.max_shift[k].max(shift);
            self.max_turn[k] = self.max_turn[k].max(turn);
            if moving.contains(&o.id) {
                self.moved[k] = true;
            }
        }
        self.steps += 1;
        if self.steps < window {
            return None;
        }
        let (tol, angle) = (w.params.still_tolerance, w.params.still_angle);
        let in_place = (0..self.moved.len())
            .all(|k| !self.moved[k] || (self.max_shift[k] <= tol && self.max_turn[k] <= angle));
        let stilled: Vec<u32> = w
            .objects
            .iter()
            .zip(&self.moved)
            .filter(|(_, m)| **m)
            .map(|((o, _), _)| o.id)
            .collect();
        if in_place && !stilled.is_empty() {
            let mut stilled = stilled;
            stilled.sort_unstable();
            return Some(stilled);
        }
        self.restart(w);
        None
    }
}

impl World {
    /// Sets the time step of the steps that follow, seconds (a push's motion runs at a finer
    /// one than the heap's settling).
    pub(crate) fn set_dt(&mut self, dt: f32) {
        self.params.dt = dt;
        self.integration.dt = dt;
    }

    /// One time step.
    pub fn step(&mut self) {
        let gravity = vector![0.0, 0.0, -self.params.gravity];
        self.floor_contacts.update(
            &self.narrow_phase,
            &self.colliders,
            &self.bodies,
            self.params.dt,
            self.params.gravity,
        );
        self.pipeline.step(
            &gravity,
            &self.integration,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.ccd,
            &self.floor_contacts,
            &(),
        );
        self.steps += 1;
    }

    fn moving_ids(&self) -> Vec<u32> {
        self.objects
            .iter()
            .filter(|(_, h)| {
                self.bodies.get(*h).is_some_and(|b| {
                    !b.is_sleeping()
                        && (b.linvel().norm() >= self.params.rest_linear_speed
                            || b.angvel().norm() >= self.params.rest_angular_speed)
                })
            })
            .map(|(o, _)| o.id)
            .collect()
    }

    /// Steps until every object has been at rest for `rest_steps` consecutive steps, or until
    /// over a still window every object that moved kept its centre within the still tolerance
    /// and its orientation within the still angle (those objects are then put to sleep where
    /// they are, velocities zeroed), or the cap.
    /// At the cap, `moving` names every object that was above the rest speeds in any of the
    /// last `rest_steps` steps (the window that would have had to be quiet), not only at the
    /// last step, so an object hovering around a threshold is named too.
    pub fn settle(&mut self) -> Settled {
        let start = self.steps;
        let window = self.params.rest_steps.max(1);
        let mut recent: alloc::collections::VecDeque<Vec<u32>> =
            alloc::collections::VecDeque::with_capacity(window);
        let mut still = StillWindow::new(self);
        let mut quiet = 0;
        while self.steps - start < self.params.max_settle_steps {
            self.step();
            let moving = self.moving_ids();
            if moving.is_empty() {
                quiet += 1;
                if quiet >= self.params.rest_steps {
                    return Settled {
                        steps: self.steps - start,
                        at_rest: true,
                        moving: Vec::new(),
                        stilled: Vec::new(),
                    };
                }
            } else {
                quiet = 0;
            }
            if let Some(stilled) = still.observe(self, &moving) {
                for (o, h) in &self.objects {
                    if stilled.contains(&o.id) {
                        if let Some(b) = self.bodies.get_mut(*h) {
                            b.sleep();
                        }
                    }
                }
                return Settled {
                    steps: self.steps - start,
                    at_rest: true,
                    moving: Vec::new(),
                    stilled,
                };
            }
            if recent.len() == window {
                recent.pop_front();
            }
            recent.push_back(moving);
        }
        let mut moving: Vec<u32> = recent.into_iter().flatten().collect();
        moving.sort_unstable();
        moving.dedup();
        Settled {
            steps: self.steps - start,
            at_rest: false,
            moving,
            stilled: Vec::new(),
        }
    }
}
