//! The world a vehicle drives in, as plain data: the road's friction map ([`Road`], SPEC §6)
//! and the ground-plane geometry of a course (SPEC §7) — reference paths ([`Path`]: [`Line`],
//! [`Circle`], the smooth double lane change [`SmoothDlc`], the ISO 3888-1 course
//! [`Iso3888Layout`]) and the cone check of a vehicle's footprint ([`cones_hit`] with
//! [`BodyRect`] and [`Cone`]).
//!
//! ISO 8855 axes (x forward along the course, y to the left, heading positive to the left);
//! lengths in metres, angles in radians. Nothing here depends on the vehicle, the plant or
//! the controller: the plant reads the road, the driver follows the path, the run's
//! analysis counts the cones.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod path;
pub mod road;

pub use path::{
    cones_hit, BodyRect, Circle, Cone, ConeHit, Iso3888Layout, Line, Path, PathSampler, Pose, Side,
    SmoothDlc,
};
pub use road::{FrictionPatch, Road};
