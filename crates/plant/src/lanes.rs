//! Batch lanes: up to `L` independent plants stepped in lock-step, with the tire model of
//! all their wheels evaluated together in structure-of-arrays form.
//!
//! A step of the lanes is, per lane, exactly [`Plant::step`] cut at its tire pass: the
//! actuators, implicit spin and slip, the body and suspension update and the state check,
//! then the evaluation's kinematics and tire inputs (pass 1, (P2)–(P5)); then the tire pass
//! of every lane at once; then, per lane, the loads on the body, the 6×6 solve and the
//! outputs ((P9)–(P10)). For UA tires on every wheel the tire pass is
//! [`UaTire::forces_and_stiffness_batch`] on groups of `W` tires ([`TireGrouping`]: within
//! one plant, or over the (lane, wheel) pairs of all lanes)
//! (fixed-width `[f64; W]` arrays the compiler vectorises on stable Rust, no target
//! features needed); the load laws (a logarithm and exponentials per tire) stay the scalar
//! library calls of the one-run path, wheel by wheel. Other tire models take their one-run
//! tire pass lane by lane.
//!
//! **Bit-identity.** Each lane does the same IEEE operations in the same order as a plant
//! stepped alone: the per-lane parts are the one-run code itself, and the batch kernel
//! repeats the scalar UA evaluation operation for operation (branches as selects; elements
//! off its common path are evaluated by the scalar path). So a lane's states and outputs are
//! bit for bit those of [`Plant::step`] (test `lanes` of this crate).
//!
//! **Masks.** A lane whose run has ended ([`PlantLanes::end`]) or whose step failed is no
//! longer stepped; the others go on. A group of fewer than `L` plants (the last group of a
//! run count that `L` does not divide) is simply a shorter group.
//!
//! What each run does between steps (driver, controller, road or fault changes) stays the
//! caller's, per lane, through [`PlantLanes::plant_mut`].

// Lane-index loops address several per-lane arrays at once.
#![allow(clippy::needless_range_loop)]

use multiaxle_tire::{TireEvaluation, TireInput, UaTire, UA_BATCH_WIDTH};

use crate::params::PlantError;
use crate::plant::{BodyKinematics, Plant, PlantInputs};

/// How the UA tire kernel's groups of `W` tires are taken.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TireGrouping {
    /// Groups of `W` consecutive wheels of one plant, written straight into its evaluation
    /// (a plant's last wheels one by one if `W` does not divide their number). The 16
    /// wheels of the 8-axle vehicle fill groups of 2, 4 or 8 without any other run.
    #[default]
    WithinPlant,
    /// The (lane, wheel) pairs of all stepped lanes in one list, cut into groups of `W`
    /// (a group may span two runs; a short last group is padded), gathered and scattered
    /// through a buffer.
    AcrossRuns,
}

/// Up to `L` plants stepped together; the UA tire kernel takes `W` tires at a time
/// (default [`UA_BATCH_WIDTH`]).
#[derive(Clone, Debug)]
pub struct PlantLanes<const L: usize, const W: usize = UA_BATCH_WIDTH> {
    plants: Vec<Plant>,
    /// Lanes still stepped.
    active: [bool; L],
    /// The error that ended a lane, if a step failed.
    errors: Vec<Option<PlantError>>,
    /// The (lane, wheel) pairs of this step's batch tire pass (reused, so that the step
    /// allocates nothing after the first).
    elements: Vec<(usize, usize)>,
    /// The kernel's results, in the order of `elements`.
    results: Vec<TireEvaluation>,
    grouping: TireGrouping,
}

impl<const L: usize, const W: usize> PlantLanes<L, W> {
    /// Groups `plants` (1 to `L` of them) into lanes, all active. Errors name the count
    /// when it is 0 or above `L`.
    pub fn new(plants: Vec<Plant>) -> Result<Self, PlantError> {
        if plants.is_empty() || plants.len() > L || W == 0 {
            return Err(PlantError::InvalidParams {
                field: "lanes".into(),
                message: format!(
                    "{} plants in lanes of {L} (kernel width {W}): need 1 to {L}",
                    plants.len()
                ),
            });
        }
        let n = plants.len();
        let mut active = [false; L];
        active[..n].iter_mut().for_each(|a| *a = true);
        let wheels: usize = plants.iter().map(Plant::wheel_count).sum();
        Ok(Self {
            plants,
            active,
            errors: vec![None; n],
            elements: Vec::with_capacity(wheels),
            results: Vec::with_capacity(wheels + W),
            grouping: TireGrouping::default(),
        })
    }

    /// The lanes with the kernel's groups taken as `grouping` says (the results are the
    /// same bits either way; only the cost differs).
    pub fn with_grouping(mut self, grouping: TireGrouping) -> Self {
        self.grouping = grouping;
        self
    }

    /// Number of plants (active or not).
    pub fn len(&self) -> usize {
        self.plants.len()
    }

    /// Whether there are no plants (never: [`PlantLanes::new`] refuses none).
    pub fn is_empty(&self) -> bool {
        self.plants.is_empty()
    }

    /// The plant of `lane`. Panics if `lane` ≥ [`PlantLanes::len`].
    pub fn plant(&self, lane: usize) -> &Plant {
        &self.plants[lane]
    }

    /// The plant of `lane`, to change its road, faults or state between steps as a run
    /// would. Panics if `lane` ≥ [`PlantLanes::len`].
    pub fn plant_mut(&mut self, lane: usize) -> &mut Plant {
        &mut self.plants[lane]
    }

    /// Whether `lane` is still stepped (false past [`PlantLanes::len`]).
    pub fn is_active(&self, lane: usize) -> bool {
        lane < self.plants.len() && self.active[lane]
    }

    /// Number of lanes still stepped.
    pub fn active_count(&self) -> usize {
        self.active.iter().filter(|a| **a).count()
    }

    /// Ends `lane`'s run: it is no longer stepped (its plant keeps its last state).
    pub fn end(&mut self, lane: usize) {
        if lane < L {
            self.active[lane] = false;
        }
    }

    /// The error of the step that ended `lane`, if one did.
    pub fn error(&self, lane: usize) -> Option<&PlantError> {
        self.errors.get(lane).and_then(Option::as_ref)
    }

    /// The plants, in lane order.
    pub fn into_plants(self) -> Vec<Plant> {
        self.plants
    }

    /// Advances every active lane by one step, lane `i` with `inputs[i]` (the inputs of
    /// ended lanes are ignored). A lane whose step fails ends with that error
    /// ([`PlantLanes::error`]); the others are unaffected. Returns the number of lanes
    /// stepped. Panics if `inputs` is shorter than [`PlantLanes::len`].
    pub fn step(&mut self, inputs: &[PlantInputs]) -> usize {
        let n = self.plants.len();
        assert!(inputs.len() >= n, "{} inputs for {n} lanes", inputs.len());
        // Per lane: the step up to its closing evaluation, then the evaluation's first part.
        let mut kin: [Option<BodyKinematics>; L] = [None; L];
        for l in 0..n {
            if !self.active[l] {
                continue;
            }
            let p = &mut self.plants[l];
            match p.advance(&inputs[l]) {
                Ok(()) => kin[l] = Some(p.evaluate_kinematics()),
                Err(e) => {
                    self.active[l] = false;
                    self.errors[l] = Some(e);
                }
            }
        }
        // The tire pass of all stepped lanes.
        self.elements.clear();
        for l in 0..n {
            if kin[l].is_none() {
                continue;
            }
            let p = &mut self.plants[l];
            if self.grouping == TireGrouping::WithinPlant {
                if !p.ua_tire_pass_batch::<W>() {
                    p.tire_pass();
                }
            } else if p.ua_tires().is_some() {
                p.ua_load_laws();
                self.elements.extend((0..p.wheel_count()).map(|j| (l, j)));
            } else {
                p.tire_pass();
            }
        }
        self.batch_ua_tires();
        // Per lane: the rest of the evaluation.
        let mut stepped = 0;
        for l in 0..n {
            if let Some(k) = &kin[l] {
                self.plants[l].evaluate_loads(k);
                stepped += 1;
            }
        }
        stepped
    }

    /// The UA tire kernel over `elements` in groups of `W`; a short last group is padded
    /// with copies of its first element (evaluated and dropped).
    fn batch_ua_tires(&mut self) {
        self.results.clear();
        let plants = &self.plants;
        let operands = |&(l, j): &(usize, usize)| -> (&UaTire, &TireInput, f64, (f64, f64, f64)) {
            let p = &plants[l];
            let tires = p.ua_tires().expect("only UA lanes are batched");
            let (tin, ta, st) = p.tire_operands(j);
            (&tires[j], tin, ta, st)
        };
        for group in self.elements.chunks(W) {
            let ops: [_; W] = core::array::from_fn(|k| operands(&group[k.min(group.len() - 1)]));
            let out = UaTire::forces_and_stiffness_batch::<W>(
                ops.map(|o| o.0),
                ops.map(|o| o.1),
                ops.map(|o| o.2),
                ops.map(|o| o.3),
            );
            self.results.extend_from_slice(&out[..group.len()]);
        }
        for (&(l, j), e) in self.elements.iter().zip(self.results.iter()) {
            self.plants[l].set_tire_evaluation(j, *e);
        }
    }
}
