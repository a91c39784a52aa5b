//! The linear-model plant: the node steps δẋ = A·δx + B·δu instead of the nonlinear
//! f(x, u), as the paper's ESSENCE loop allows (section 8: the loop runs on the nonlinear
//! model or on linear models), scheduled over a grid of trim points.
//!
//! # The model
//! At each airspeed of the grid (`linear_airspeeds_m_s`; by default the initial airspeed
//! alone) the aircraft is trimmed in level flight at the session's altitude with the node's
//! own trim, and linearised there with [`vtol_dynamics::linearize`] (paper section 7): the
//! operating point (x₀, u₀), its reduced derivative ẋ₀ (the trim's own motion ṗ₀ = R₀v₀ and
//! ė₀ = ω₀, plus the trim residual), A and B. Three more columns (W, ∂f/∂wind) carry a steady
//! wind as a disturbance input, and an output map y = y₀ + C·δx + D·δu + C_w·wind gives the
//! loads ([`schedule`]). The velocity state is the earth-axis velocity's deviation (in the
//! trim's body axes), an exact linear change of coordinates of the linearization's body-axis
//! one that keeps the position kinematics exact ([`schedule`]'s doc says why). Between grid
//! points every one of these is interpolated linearly in the current airspeed along the
//! heading (the horizontal air-relative velocity's component along the aircraft's heading:
//! the grid's trims are level flight along theirs; in straight flight without sideslip it is
//! the airspeed, and a hover drifting sideways stays on the hover model), the attitude of x₀
//! by slerp; outside the grid the end point is held. Crossing a grid point changes the model
//! continuously (no step), its slope only.
//!
//! # Integration
//! The plant integrates the full state (NED position, body velocity, quaternion, rates,
//! actuator and element states) with the node's scheme: classical RK4 with the commands
//! held over the node's `dt`, the quaternion renormalised after each step. At every stage
//! the state is reduced about the operating point of its airspeed (δx), the linear model
//! gives the reduced derivative, and that is mapped back to the full state ([`LinearPlant`]).
//!
//! # Attitude, and the validity range
//! The linear attitude states are a rotation vector e in body axes, q = q₀ ⊗ Exp(e).
//! Heading is ignorable: in still or steady air and without terrain, f is the same at every
//! heading and horizontal position (A's x_N, y_E columns are exactly zero), so the operating
//! point is taken at the aircraft's current heading (q₀ turned by the yaw of q) and the
//! position derivative turned back to NED by it. Only roll and pitch away from the trim
//! attitude are then small-angle increments; the linear attitude kinematics
//! ė = ω + ½ e × ω₀ are mapped to the quaternion exactly, q̇ = ½ q ⊗ J_r(e)·ė, so the
//! quaternion stays a rotation whatever e. The linear model's own error is second order:
//! about (e²/2) relative on the gravity components, 1.5 % at 10° of roll or pitch from
//! trim, 3.4 % at 15°, and likewise in the velocity and rotor-speed deviations (thrust goes
//! with Ω²: a 10 % speed change is off by 5 % in thrust increment). Read it as valid within
//! about ±15° of roll and pitch from trim, rotor speeds within ±10 % of trim and speeds within
//! half a grid spacing of a grid point; far from them it is a linear model, not the aircraft.
//! Two limits are first order, not second. A trim at a kink of the model (a wing past its
//! stall angle, an effector at its limit) is linearised as the mean of the two one-sided
//! slopes: the Lift+Cruise's trim at 30 m/s has its wing past the 10.5° stall and the linear
//! plant is 11 % off there on 1 % inputs (against 1 % at 45 m/s). And between grid points the
//! model is the interpolation of two trims, not the trim there: a speed change of δV
//! off a grid point errs by about δV·ΔV times the trim curve's curvature (a 1 m/s head wind
//! at 45 m/s: 16 % of the response with points 10 m/s apart, 7 % 5 m/s apart, 2 % on the
//! point). Put grid points where the session flies.
//! The heading's 3-2-1 yaw is undefined at ±90° of pitch (a tail-sitter in hover): the plant
//! is not for that attitude.
//!
//! # What the outputs are
//! - `AircraftState`: position, velocities, quaternion, Euler angles, rates and the air data
//!   (airspeed, α, β) are the plant's state and its exact kinematics; the accelerations are
//!   the linear model's derivative; the specific force is v̇ + ω × v − g in body axes from
//!   that derivative (what the nonlinear model's specific force equals).
//! - `Loads`: every field is a linear estimate from the output map: element forces and
//!   moments, rotor thrust, torque, power, speed and induced velocity, the total force and
//!   moment, the total power (the sum of the rotors' linear powers).
//!
//! # Inputs, failures and controls
//! Every input goes through B, whatever its size: a failed or stuck effector is held at its
//! value exactly as on the nonlinear plant (internal actuators: by the node; external: by
//! the actuators bridge), and the linear model sees that value's deviation from u₀. A rotor
//! failed to idle is a 100 % input: the linear thrust loss is the tangent's, twice the real
//! one for thrust ∝ Ω², and the node says so on its standard error when it applies such a
//! failure (measured: the rotor-failure session sinks 51 m on the linear plant and fails its
//! vertical band; failures are for the nonlinear plant). Wind acts through W (linear in the wind); a reset re-trims as on the
//! nonlinear plant and starts the linear state from that trim (at another altitude it
//! re-builds the grid there first). A start on the ground, or a ground plane, is refused:
//! gear contact is not a linear model.

mod options;
mod plant;
pub mod schedule;

pub use options::{check_grid, LinearPlantError, Plant, PlantOptions};
pub use plant::LinearPlant;
pub use schedule::{OperatingPoint, Schedule};
