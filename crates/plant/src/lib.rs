//! The nonlinear N-axle plant (SPEC §6): a rigid sprung body in six DOF,
//! per wheel a suspension-travel DOF and a spin DOF (6 + 2N + 2N DOF), plus tire relaxation,
//! motor-lag and steering-lag states; in-wheel motors with hub reducers; a flat road with a
//! friction map (the road itself, [`multiaxle_world::Road`], is the world crate's). ISO 8855 axes throughout (x forward, y left, z up).
//!
//! ```no_run
//! use multiaxle_plant::{examples, Plant, PlantInputs};
//! let mut plant = Plant::new(examples::paper_8x8()).unwrap(); // settled at rest
//! plant.set_forward_speed(80.0 / 3.6);
//! let mut input = PlantInputs::zeros(plant.wheel_count());
//! input.steer_rad = 0.02;
//! let out = plant.step(&input).unwrap();
//! println!("r = {} rad/s, F_z,1 = {} N", out.body.r_radps, out.wheels[0].fz_n);
//! ```
//!
//! # Model and derivation
//!
//! **Bodies.** The sprung body S (mass m_s, principal inertia I = diag(I_xx, I_yy, I_zz)
//! about its CG) has pose (p, R), R = R_z(ψ) R_y(θ) R_x(φ) world ← body, world velocity V of
//! its CG and body-axis angular velocity ω. Wheel j is an *assembly*: a point mass m_u at its
//! centre, a carrier that cannot rotate relative to S (so it passes every moment to S), a
//! spinning part (wheel, tire, hub) of spin inertia J_w and a motor rotor J_r geared by i.
//!
//! **(P1) Suspension joint and roll centre.** The assembly slides relative to S along a fixed
//! body-frame unit vector e_j (the travel, bump positive, coordinate s_j from the design
//! position) and is rigidly guided in every other direction. e_j lies in the body y–z plane,
//! tilted outward by γ with tan γ = 2 h_rc / B: the line through the contact point normal to
//! e_j then meets the centre line at h_rc, i.e. the body's instantaneous centre relative to
//! the ground is the roll centre. The spring-damper (preload + k s + bump stop + c ṡ) acts
//! along e_j; the joint carries the rest. The horizontal tire forces therefore enter the body
//! partly through the rigid guide, as a linkage with that roll centre does (the *geometric*
//! load transfer), partly through the springs (the *elastic* load transfer, which rolls the
//! body): load transfer, roll and pitch are outputs of the dynamics. This is the swing-arm
//! model in the limit of a long arm; it scrubs the contact laterally by ṡ sin γ, as a real
//! linkage of that roll centre does. Anti-pitch geometry is not modelled (pitch centre at the
//! ground).
//!
//! **(P1b) Anti-roll bar and camber.** An axle's anti-roll bar of roll stiffness K (N·m/rad)
//! adds to each of its wheels, along the travel and with the spring's sign (compression
//! positive), the force F_bar,j = (K / B²)(s_j − s_j′) (j′ the other wheel of the axle): equal
//! and opposite on the two wheels, so it carries no weight and only resists roll; for the
//! body rolled by φ against the axle (s_L − s_R = −B φ) the two forces make the moment
//! −K φ, i.e. the bar adds K to the springs' roll stiffness k_s B²/2 (Gillespie,
//! *Fundamentals of Vehicle Dynamics*, ch. 9; Milliken & Milliken, *Race Car Vehicle
//! Dynamics*, ch. 18). Its potential energy ½ (K / B²)(s_L − s_R)² is not in the energy
//! check of the tests (which run without bars). Camber ε (> 0: wheel top outward, the same
//! on both sides) is set per axle as static camber plus a gain per metre of the wheel's own
//! bump travel, ε_j = ε₀ + g s_j; the tire receives the inclination
//! γ_j = ŷ_w,j·ẑ ∓ ε_j (− on the left, + on the right: ISO γ > 0 leans the top toward −y),
//! the body's lean plus the camber, summed as small angles. Camber turns only the tire's
//! inclination input: the spin axis used for the carrier moments (P9) stays the body's.
//!
//! **(P2) Kinematics.** ρ_j = a_j + s_j e_j (body frame, from the sprung CG); wheel centre
//! w_j = p + R ρ_j, velocity V_w = V + R(ω × ρ_j + ṡ_j e_j). In body axes the centre's
//! acceleration is A_j = V̇_b + ω̇ × ρ_j + c_j + s̈_j e_j with V̇_b = Rᵀ V̇ and
//! c_j = ω × (ω × ρ_j) + 2 ṡ_j ω × e_j.
//!
//! **(P3) Tire vertical force.** A massless radial spring-damper between centre and road:
//! F_z = max(0, k_t δ + c_t δ̇) for δ = r_0 − z_w > 0, else 0 (no pull-down: the damper
//! cannot hold a wheel on the road). The contact point c_j is directly below the centre on
//! the (flat) road; d_j = c_j − w_j = (0, 0, −z_w).
//!
//! **(P4) Tire frame.** x̂_t is the steered wheel heading R(cos δ_j, sin δ_j, 0) projected on
//! the road and normalised, ŷ_t = ẑ × x̂_t; the spin axis is ŷ_w = R(−sin δ_j, cos δ_j, 0)
//! (tilted with the body: inclination γ ≈ ŷ_w·ẑ is passed to the tire).
//!
//! **(P5) Slip kinematics (ISO 8855).** The material contact point moves at
//! V_s = V_w + ω_w × d + ω_j g_j with g_j = ŷ_w × d ≈ −r x̂_t (r = z_w, the loaded radius,
//! used as the slip radius r_e so that slip power and spin torque use the same lever: the
//! energy budget closes exactly). V_x = (V_w + ω_w × d)·x̂_t, V_sx = V_s·x̂_t = V_x − ω r,
//! V_sy = V_s·ŷ_t; steady-state κ = −V_sx/|V_x|, tan α = −V_sy/|V_x|.
//!
//! **(P6) Low speed and standstill.** The denominators |V_x| are replaced by
//! V_e = max(|V_x|, v_low) (default v_low = 0.5 m/s) inside the relaxation equations below,
//! never divided by: at standstill σ κ̇' = −V_sx integrates the slip *displacement*, so the
//! tire is a stiff spring (C/σ) in series with a damper (C/v_low) rather than a singular slip;
//! above v_low the equations are exactly the ISO slips with first-order relaxation.
//! Rolling resistance is a moment M_y = −f_rr F_z r · V_r/√(V_r² + (0.1 m/s)²), V_r = ω r,
//! which changes sign smoothly at zero rolling speed.
//!
//! **(P7)–(P8) Transient slip and spin, implicit.** With relaxation lengths σ_x, σ_y
//! (tire properties): σ_x κ̇' + V_e κ' = −V_sx, σ_y (tan α')˙ + V_e tan α' = −V_sy, and the
//! spin equation (J_w + i² J_r) ω̇ = T + M_y + F·g. The spin inertia is small against the
//! tire's slip stiffness (a stiff ω–κ' loop, ≈ 5000 1/s at standstill for the heavy tire), so
//! κ' and ω are advanced together implicitly (Crank–Nicolson in the default scheme, backward
//! Euler in the first-order one, see (P12)) with the tire force linearised about the
//! current slip with the model's own slip stiffness C_x(F_z):
//! F_x ≈ F_x(κ'_n) + C_x (κ'_θ − κ'_n), κ'_θ = θ κ'_{n+1} + (1 − θ) κ'_n — a 2×2 linear solve
//! per wheel. tan α' is implicit in its own decay the same way (F_y linearised with
//! C_α/(1 + tan²α')). The spin equation takes the linearised force over the step; the body
//! takes the model's force at the current slip state (every force of one evaluation belongs
//! to one instant). The slopes are the model's slopes at zero slip: they keep the stiff loop
//! stable, but they over-estimate the tangent of a partly sliding tire, so a linearised
//! change C (κ'_θ − κ'_n) alone is only first-order accurate. The default scheme therefore
//! extrapolates the force's own change over the last step to mid-step and lets the slope act
//! only on how much this step's slip change differs from that extrapolation:
//! F̄ = F_n + ½ (F_n − F_{n−1} − C (κ'_n − κ'_{n−1})) + θ C (κ'_{n+1} − κ'_n), second order and,
//! for a scalar model of the loop, stable for any tangent between 0 and C. For a
//! saturating tire the initial slope over-estimates the tangent, which only adds numerical
//! damping to the stiff loop; the force itself comes from the model each step, and the
//! linearised force is capped at max(|F(κ'_n, α'_n)|, μ F_z) (spin and slip then follow the
//! capped force explicitly) so the extrapolation cannot exceed the friction limit.
//!
//! **(P9) Moment through the carrier.** Angular momentum of the spinning parts about the axle:
//! H_j = (J_w + i J_r) ω_j ŷ_w (the rotor turns i times faster, J_r i² is its share of the
//! spin energy, J_r i of the momentum). The assembly's moment balance gives the moment it
//! passes to S:
//! M_J = d × F + M_y ŷ_w + M_z ẑ − (J_w + i J_r) ω̇ ŷ_w − ω_w × H_j,
//! whose axle component is the motor reaction −T (plus the small rotor-acceleration
//! difference). The steering rate's gyroscopic term (δ̇ ẑ × H) is neglected.
//!
//! **(P10) Newton–Euler of S with the assemblies articulated.** Writing the point mass's
//! equation along e_j and normal to it (joint force f⊥ = P⊥(m_u A_j − F_ext,j),
//! P⊥ = I − e eᵀ, F_ext = road force + m_u g, spring force F_s on the body +F_s e) and
//! eliminating the joint forces gives, in body axes,
//!
//! ```text
//! [ m_s I + Σ m_u P⊥          −Σ m_u P⊥[ρ]×        ] [V̇_b]   [ m_s g + F_aero + Σ q_j                       ]
//! [ Σ m_u [ρ]× P⊥      I − Σ m_u [ρ]× P⊥ [ρ]×      ] [ ω̇ ] = [ −ω × Iω + ρ_a × F_aero + Σ (ρ_j × q_j + M_J) ]
//! q_j = P⊥ (F_ext,j − m_u c_j) + F_s e_j
//! s̈_j = (e·F_ext,j − F_s)/m_u − e·(V̇_b + ω̇ × ρ_j + c_j)
//! ```
//!
//! a symmetric positive-definite 6×6 system (the articulated-body inertia of S with its
//! sliders), solved by Cholesky every step — no 22×22 (for N = 8) mass matrix. Aerodynamic
//! drag ½ρ C_dA u|u| acts along the heading at the centre of pressure (above the sprung CG).
//! Nothing else is dropped: the whole-vehicle moment balance of SPEC §6.3 and the energy
//! budget of §6.5 hold up to the integration error.
//!
//! **(P11) Actuators.** Motor torque (at the wheel) and the first-axle angle follow their
//! commands by first-order lags solved exactly over a step; the motor envelope is in
//! [`motor`], the steering geometry (exact turn-centre form of SPEC §2) in [`steering`].
//!
//! **(P12) Integration.** Fixed step h, one force evaluation per step. The evaluation
//! depends on the state only and is taken at the end of every step, so that
//! [`Plant::outputs`] always describe [`Plant::time_s`]; the next step starts from it. A step
//! then solves spin and slip implicitly for each wheel with the new inputs, and moves the
//! body and the suspension explicitly. Two schemes ([`IntegrationScheme`]):
//!
//! - *Second order (default, h = 2 ms)*, an IMEX Crank–Nicolson / Adams–Bashforth 2
//!   scheme. V, ω, ṡ advance by AB2, h (3/2 a_n − 1/2 a_{n−1}); p and s by the trapezoid of
//!   old and new velocities, the Euler angles likewise with their rates taken at the
//!   predicted mid-step angles. ω_j, κ', tan α' are Crank–Nicolson (θ = 1/2) in their own
//!   stiff terms; the body-driven slip velocities V_x, V_sy that force them, the rolling
//!   radius in V_x − ω r, the low-speed denominator V_e and the rolling resistance are
//!   extrapolated to mid-step from this and the previous evaluation (in the tire frame, so
//!   that the steering's own motion is extrapolated too). The spin equation takes the exact
//!   mean of the motor lag over the step within the motor envelope at the extrapolated
//!   mid-step spin rate; the delivered torque at the end of the step lies within the envelope
//!   at the new spin rate. A lag-free actuator (or one whose lag is no longer than the step,
//!   which the step could not resolve) steps to the held command at the start of the step:
//!   the evaluation is then repeated at the new angle or torque (only when a command
//!   changed), and the multistep history is shifted by the jump this makes in the
//!   accelerations, slip velocities and tire forces, so that only the smooth part of the
//!   motion is extrapolated; so is a new road ([`Plant::set_road`]). The first step after
//!   [`Plant::new`], [`Plant::settle`] or [`Plant::set_forward_speed`] is an Euler step (no
//!   history yet).
//! - *First order (h = 1 ms was its default)*: semi-implicit (symplectic) Euler — V, ω, ṡ
//!   from the accelerations at t_n, p, Euler angles, s from the new velocities — with ω_j,
//!   κ', tan α' by backward Euler at the torque the motor reaches at the end of the step.
//!
//! Against a reference at 1/16 of the step, the default scheme at 2 ms is 70–120× more
//! accurate on an open-loop lane change than the first-order one at 1 ms, and its error
//! falls close to fourfold per halving of the step (test `convergence`; the closed-loop
//! E-drive lane change of `multiaxle-sim`'s tests likewise). Crank–Nicolson is A-stable but
//! not L-stable: the stiff ω–κ' loop at standstill decays with alternating sign (≈ −0.67 per
//! step at 2 ms) rather than monotonically. Deterministic (no threads, fixed summation order).
//! Every step checks the state; a non-finite value stops the run with
//! [`PlantError::NonFinite`] naming the time and the state. The step allocates nothing.
//!
//! **Static equilibrium.** [`Plant::new`] solves heave, roll, pitch and every travel so that
//! all accelerations vanish (Newton on the plant's own force model), so runs start at rest
//! on the springs.
//!
//! **Simplifications.** Flat road; the contact point is below the wheel centre (no tire
//! width or camber contact shift); the wheel's own non-spin inertia is lumped into S; the
//! spin kinetic energy ignores the body's rotation component about the axle; linear springs
//! and dampers with an optional linear bump stop; the rotor's gyroscopic coupling uses the
//! carrier's rotation without δ̇.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod from_vehicle;
pub use from_vehicle::{default_step_s, step_divides, COARSE_MAX_RATE_TIMES_STEP, COARSE_STEP_S};
mod math;
pub mod motor;
mod params;
mod plant;
pub mod steering;

pub mod examples;

pub use motor::{MotorCondition, MotorFault};
pub use params::{
    AeroParams, AxleParams, BumpStop, IntegrationParams, IntegrationScheme, MotorParams,
    PlantError, PlantParams, SteeringParams,
};
pub use plant::{
    BodyOutput, Plant, PlantInputs, PlantOutputs, PlantState, WheelOutput, WheelState,
};
