//! A cache of the optimal preview driver's gain designs, for callers that make many runs of
//! the same vehicle (a parameter sweep, the paper's experiments).
//!
//! Each run of the optimal preview law designs its gains on the speed grid as it needs them
//! (a 21-state Riccati equation and a 200-sample preview series per grid speed for the
//! default 8-axle vehicle, about 5 designs in a double lane change). Runs of one vehicle
//! and one driver at nearby speeds ask for the same designs again; a [`DesignCache`] shared
//! by them designs each once.
//!
//! - **What is cached:** the [`PreviewGains`] of one design, i.e. the result of
//!   [`design_gains`]`(vehicle, params, optimal, u)`. Failed designs are not kept (a
//!   speed that cannot be designed is designed, and fails, again).
//! - **The key** (`DesignKey`): the exact bits of every input of the design: the design
//!   vehicle (mass, yaw inertia, each axle's position, cornering stiffness and steering
//!   ratio, the reference axle, the actuator lag, the yaw feed-forward table), every field of
//!   the [`SteeringParams`] and of the [`OptimalPreviewParams`], and the design speed. Two
//!   inputs that differ in one bit (0.0 and −0.0 included) are different entries, so a hit
//!   returns exactly the gains a fresh design would: the outputs of a run do not depend on
//!   whether, or in which order, other runs filled the cache.
//! - **The bound:** at most [`DesignCache::capacity`] entries (about 3 kB each with its key for the
//!   default driver); when full, the oldest entry is dropped first.
//! - **Threads:** the cache is `Sync`; the runs of all worker threads may share one (behind
//!   an `Arc`). A design is computed outside the lock, so two threads missing the same entry
//!   at once both design it (the same bits) and one insertion is kept.
//!
//! There is no global state: the caller creates the cache, hands it to the drivers it builds
//! ([`crate::OptimalPreviewDriver::sharing_designs`]) and drops it when done.

use std::collections::{HashMap, VecDeque};
use std::sync::{Arc, Mutex, MutexGuard};

use crate::driver::{DriverError, SteeringParams};
use crate::optimal::{
    design_gains, DesignVehicle, InternalModel, OptimalPreviewParams, PreviewGains,
};

/// Entries a [`DesignCache::default`] holds: the designs of some 200 runs of distinct
/// vehicles (5 each in a double lane change), about 3 MB for the default 8-axle driver.
pub const DEFAULT_CAPACITY: usize = 1024;

/// The exact bits of the inputs of one gain design (module docs, "The key").
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct DesignKey(Vec<u64>);

impl DesignKey {
    /// The key of [`design_gains`]`(vehicle, params, optimal, u_mps)`.
    fn new(
        vehicle: &DesignVehicle,
        params: &SteeringParams,
        optimal: &OptimalPreviewParams,
        u_mps: f64,
    ) -> Self {
        // Destructured whole, here and below, and the linear model and the feed-forward
        // table list their own private fields the same way (`for_each_bits`): a field added
        // to any of these structs fails to compile until the key covers it (a key that
        // missed an input would hand one vehicle's gains to another). Each count comes
        // before what it counts, so no key is a prefix of another.
        let DesignVehicle {
            linear,
            actuator_lag_s,
            yaw_feedforward,
        } = vehicle;
        let mut k = Vec::with_capacity(32 + 3 * linear.axles().len());
        k.push(u_mps.to_bits());
        linear.for_each_bits(|b| k.push(b));
        k.push(actuator_lag_s.to_bits());
        match yaw_feedforward {
            None => k.push(0),
            Some(ff) => {
                k.push(1);
                ff.for_each_bits(|b| k.push(b));
            }
        }
        let SteeringParams {
            preview_time_s,
            min_preview_m,
            wheelbase_m,
            path_gain,
            steering_ratio,
            reaction_delay_s,
            neuromuscular_lag_s,
            max_road_wheel_rad,
            max_steering_wheel_rate_rad_s,
        } = *params;
        let OptimalPreviewParams {
            preview_time_s: optimal_preview_time_s,
            sample_time_s,
            accel_weight_s4_per_m2,
            min_speed_mps,
            hand_rate_weight_s2,
            internal_model,
        } = *optimal;
        for x in [
            preview_time_s,
            min_preview_m,
            wheelbase_m,
            path_gain,
            steering_ratio,
            reaction_delay_s,
            neuromuscular_lag_s,
            max_road_wheel_rad,
            max_steering_wheel_rate_rad_s,
            optimal_preview_time_s,
            sample_time_s,
            accel_weight_s4_per_m2,
            min_speed_mps,
            hand_rate_weight_s2,
        ] {
            k.push(x.to_bits());
        }
        k.push(match internal_model {
            InternalModel::Vehicle => 0,
            InternalModel::Controlled => 1,
        });
        Self(k)
    }
}

/// A bounded, thread-safe cache of gain designs (module docs).
pub struct DesignCache {
    capacity: usize,
    state: Mutex<State>,
}

#[derive(Default)]
struct State {
    map: HashMap<DesignKey, Arc<PreviewGains>>,
    /// Keys in insertion order, oldest first (the eviction order).
    order: VecDeque<DesignKey>,
    hits: u64,
    misses: u64,
}

impl Default for DesignCache {
    fn default() -> Self {
        Self::new(DEFAULT_CAPACITY)
    }
}

impl core::fmt::Debug for DesignCache {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let s = self.lock();
        f.debug_struct("DesignCache")
            .field("capacity", &self.capacity)
            .field("entries", &s.map.len())
            .field("hits", &s.hits)
            .field("misses", &s.misses)
            .finish()
    }
}

impl DesignCache {
    /// An empty cache of at most `capacity` entries (0: keeps nothing, every design is
    /// fresh).
    pub fn new(capacity: usize) -> Self {
        Self {
            capacity,
            state: Mutex::new(State::default()),
        }
    }

    /// Most entries kept.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Entries kept now.
    pub fn len(&self) -> usize {
        self.lock().map.len()
    }

    /// Whether no entry is kept.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Look-ups answered from the cache and look-ups that designed, so far.
    pub fn hits_and_misses(&self) -> (u64, u64) {
        let s = self.lock();
        (s.hits, s.misses)
    }

    /// The gains of [`design_gains`]`(vehicle, params, optimal, u_mps)`: the kept entry if
    /// there is one, else a fresh design, kept if it succeeds. The same bits either way.
    pub fn gains(
        &self,
        vehicle: &DesignVehicle,
        params: &SteeringParams,
        optimal: &OptimalPreviewParams,
        u_mps: f64,
    ) -> Result<Arc<PreviewGains>, DriverError> {
        let key = DesignKey::new(vehicle, params, optimal, u_mps);
        {
            let mut s = self.lock();
            if let Some(g) = s.map.get(&key).cloned() {
                s.hits += 1;
                return Ok(g);
            }
            s.misses += 1;
        }
        // Outside the lock: other threads go on meanwhile.
        let g = Arc::new(design_gains(vehicle, params, optimal, u_mps)?);
        self.insert(key, Arc::clone(&g));
        Ok(g)
    }

    /// Keeps `gains` under `key` unless an entry is there already (it would hold the same
    /// bits), dropping the oldest entries beyond the capacity. `gains` must be what
    /// [`design_gains`] gives for the inputs of `key`.
    fn insert(&self, key: DesignKey, gains: Arc<PreviewGains>) {
        if self.capacity == 0 {
            return;
        }
        let mut s = self.lock();
        if s.map.contains_key(&key) {
            return;
        }
        while s.map.len() >= self.capacity {
            match s.order.pop_front() {
                Some(old) => {
                    s.map.remove(&old);
                }
                None => break,
            }
        }
        s.order.push_back(key.clone());
        s.map.insert(key, gains);
    }

    /// The state; a panic elsewhere while it was held (none is expected: no design runs
    /// under the lock) leaves it consistent, so a poisoned lock is used as it is.
    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use multiaxle_core::{LinearAxle, LinearVehicle};

    fn car(mass_kg: f64) -> DesignVehicle {
        let axle = |x_m, k, steer_ratio| LinearAxle {
            x_m,
            cornering_stiffness_n_per_rad: k,
            steer_ratio,
        };
        let linear = LinearVehicle::new(
            mass_kg,
            2500.0,
            &[axle(1.2, 100_000.0, 1.0), axle(-1.5, 120_000.0, 0.0)],
            1,
        )
        .unwrap();
        DesignVehicle {
            linear,
            actuator_lag_s: 0.05,
            yaw_feedforward: None,
        }
    }

    fn bits(g: &PreviewGains) -> Vec<u64> {
        let all = [g.speed_mps].into_iter().chain(g.state.iter().copied());
        all.chain(g.preview.iter().copied())
            .chain(g.knots.iter().copied())
            .map(f64::to_bits)
            .collect()
    }

    #[test]
    fn a_cached_design_is_the_fresh_design_to_the_bit() {
        let (p, o) = (SteeringParams::default(), OptimalPreviewParams::default());
        let v = car(1500.0);
        let cache = DesignCache::new(8);
        let fresh = design_gains(&v, &p, &o, 20.0).unwrap();
        let first = cache.gains(&v, &p, &o, 20.0).unwrap();
        let again = cache.gains(&v, &p, &o, 20.0).unwrap();
        assert_eq!(bits(&first), bits(&fresh));
        assert_eq!(bits(&again), bits(&fresh));
        assert!(Arc::ptr_eq(&first, &again), "the second look-up is a hit");
        assert_eq!(cache.hits_and_misses(), (1, 1));
        assert_eq!(cache.len(), 1);
    }

    #[test]
    fn inputs_one_bit_apart_are_different_entries() {
        let (p, o) = (SteeringParams::default(), OptimalPreviewParams::default());
        let v = car(1500.0);
        let next = |x: f64| f64::from_bits(x.to_bits() + 1);
        let base = DesignKey::new(&v, &p, &o, 20.0);
        let mut heavier = v;
        heavier.linear = car(next(1500.0)).linear;
        let lag = DesignVehicle {
            actuator_lag_s: next(v.actuator_lag_s),
            ..v
        };
        let delay = SteeringParams {
            reaction_delay_s: next(p.reaction_delay_s),
            ..p
        };
        let rho = OptimalPreviewParams {
            accel_weight_s4_per_m2: next(o.accel_weight_s4_per_m2),
            ..o
        };
        let model = OptimalPreviewParams {
            internal_model: InternalModel::Controlled,
            ..o
        };
        let ff = DesignVehicle {
            yaw_feedforward: crate::YawFeedForward::sample(70.0, 8, |u| u),
            ..v
        };
        let keys = [
            DesignKey::new(&v, &p, &o, next(20.0)),
            DesignKey::new(&heavier, &p, &o, 20.0),
            DesignKey::new(&lag, &p, &o, 20.0),
            DesignKey::new(&v, &delay, &o, 20.0),
            DesignKey::new(&v, &p, &rho, 20.0),
            DesignKey::new(&v, &p, &model, 20.0),
            DesignKey::new(&ff, &p, &o, 20.0),
            DesignKey::new(&v, &p, &o, -0.0),
        ];
        for (i, k) in keys.iter().enumerate() {
            assert_ne!(*k, base, "key {i}");
        }
        assert_ne!(keys[7], DesignKey::new(&v, &p, &o, 0.0), "0.0 and −0.0");
        // In the cache: a one-bit change of the speed is a new entry (a miss), and its gains
        // are those of its own fresh design.
        let cache = DesignCache::new(8);
        cache.gains(&v, &p, &o, 20.0).unwrap();
        let other = cache.gains(&v, &p, &o, next(20.0)).unwrap();
        assert_eq!(cache.hits_and_misses(), (0, 2));
        assert_eq!(cache.len(), 2);
        assert_eq!(
            bits(&other),
            bits(&design_gains(&v, &p, &o, next(20.0)).unwrap())
        );
    }

    #[test]
    fn a_change_of_any_single_parameter_changes_the_key() {
        let (p, o) = (SteeringParams::default(), OptimalPreviewParams::default());
        let v = car(1500.0);
        let base = DesignKey::new(&v, &p, &o, 20.0);
        let next = |x: f64| f64::from_bits(x.to_bits() + 1);
        // Whole struct literals (no `..`): a field added to either struct fails to compile
        // here until the test changes it too. The vehicle's own fields are checked where
        // they are private (`for_each_bits` of the linear model and of the table).
        let SteeringParams {
            preview_time_s,
            min_preview_m,
            wheelbase_m,
            path_gain,
            steering_ratio,
            reaction_delay_s,
            neuromuscular_lag_s,
            max_road_wheel_rad,
            max_steering_wheel_rate_rad_s,
        } = p;
        let steering = |i: usize| {
            let x = |j: usize, x: f64| if i == j { next(x) } else { x };
            SteeringParams {
                preview_time_s: x(0, preview_time_s),
                min_preview_m: x(1, min_preview_m),
                wheelbase_m: x(2, wheelbase_m),
                path_gain: x(3, path_gain),
                steering_ratio: x(4, steering_ratio),
                reaction_delay_s: x(5, reaction_delay_s),
                neuromuscular_lag_s: x(6, neuromuscular_lag_s),
                max_road_wheel_rad: x(7, max_road_wheel_rad),
                max_steering_wheel_rate_rad_s: x(8, max_steering_wheel_rate_rad_s),
            }
        };
        let OptimalPreviewParams {
            preview_time_s,
            sample_time_s,
            accel_weight_s4_per_m2,
            min_speed_mps,
            hand_rate_weight_s2,
            internal_model,
        } = o;
        assert_eq!(internal_model, InternalModel::Vehicle);
        let optimal = |i: usize| {
            let x = |j: usize, x: f64| if i == j { next(x) } else { x };
            OptimalPreviewParams {
                preview_time_s: x(0, preview_time_s),
                sample_time_s: x(1, sample_time_s),
                accel_weight_s4_per_m2: x(2, accel_weight_s4_per_m2),
                min_speed_mps: x(3, min_speed_mps),
                hand_rate_weight_s2: x(4, hand_rate_weight_s2),
                internal_model: if i == 5 {
                    InternalModel::Controlled
                } else {
                    internal_model
                },
            }
        };
        let mut keys = Vec::new();
        for i in 0..9 {
            keys.push(DesignKey::new(&v, &steering(i), &o, 20.0));
        }
        for i in 0..6 {
            keys.push(DesignKey::new(&v, &p, &optimal(i), 20.0));
        }
        for (i, k) in keys.iter().enumerate() {
            assert_ne!(*k, base, "parameter {i}");
        }
    }

    #[test]
    fn the_cache_is_bounded_and_drops_the_oldest_first() {
        let (p, o) = (SteeringParams::default(), OptimalPreviewParams::default());
        let v = car(1500.0);
        let cache = DesignCache::new(2);
        for u in [10.0, 11.0, 12.0] {
            cache.gains(&v, &p, &o, u).unwrap();
        }
        assert_eq!(cache.len(), 2);
        cache.gains(&v, &p, &o, 12.0).unwrap(); // kept: a hit
        cache.gains(&v, &p, &o, 10.0).unwrap(); // dropped first: designed again
        assert_eq!(cache.hits_and_misses(), (1, 4));
        let none = DesignCache::new(0);
        none.gains(&v, &p, &o, 10.0).unwrap();
        assert!(none.is_empty());
    }
}
