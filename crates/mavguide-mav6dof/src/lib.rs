//! The nonlinear 6-DOF MIT micro air vehicle of R. J. Dailey's 2002 thesis (Appendix A.1,
//! section 4), with its inner loops, trim and analyses, as specified in the project's model
//! specification; `docs/aircraft-model.md` restates it and what was measured against it.
//!
//! * [`params`]: every number (Table A.1.1 derivatives, geometry, mass, inertias, thrust,
//!   servo, loop gains, integrator step), defaults = the spec, TOML loading, validation.
//! * [`model`]: validated parameters plus derived constants.
//! * [`aero`], [`propulsion`]: the force and moment build-up.
//! * [`dynamics`]: the 17-state rigid body (Beard & McLain, quaternion attitude).
//! * [`integrator`]: fixed-step RK4 with held inputs.
//! * [`control`]: altitude, speed and heading-rate inner loops.
//! * [`trim`]: level flight and coordinated turns by Newton.
//! * [`aircraft`]: [`Mav6Dof`], the closed-loop aircraft implementing
//!   [`mavguide_vehicle::Vehicle`]; the command is a heading rate ψ̇_c, positive right.
//! * [`analysis`]: trim report, step response, turn capability, open-loop modes.
//! * [`linear`]: SISO state-space loops: poles, frequency response, margins, root locus.
//! * [`mod@loops`]: the thesis's four loops (Figures 4.1.2–4.1.5) linearised about trim.
//!
//! Deterministic: no randomness, no threads, no clocks.
//!
//! ```
//! use mavguide_mav6dof::{analysis, MavParams};
//! let t = analysis::trim_level(&MavParams::default(), 10.0).unwrap();
//! assert!((t.alpha_deg - 1.87).abs() < 0.02 && (t.elevator_deg - 0.56).abs() < 0.02);
//! ```
#![deny(missing_docs)]

pub mod aero;
pub mod aircraft;
pub mod analysis;
pub mod control;
pub mod dynamics;
pub mod integrator;
pub mod linear;
pub mod loops;
pub mod math;
pub mod model;
pub mod params;
pub mod propulsion;
pub mod trim;

pub use aircraft::{Mav6Dof, Mav6DofError};
pub use analysis::{
    guidance_turn_capability, modes, step_response, trim_level, turn_capability, Mode, StepReport,
    TrimReport, TurnRow,
};
pub use loops::{loops, Loop, LoopReport, LoopsReport};
pub use model::Model;
pub use params::{MavParams, ParamError};
