//! # zerog-ffi
//!
//! The C ABI of zerog, for firmware: the controller a control engineer chose on the host goes
//! into the joint controller's firmware unchanged. `include/zerog.h` is generated from this
//! crate by cbindgen (and a check fails when the committed header is stale).
//!
//! - **Model**: generated at build time from a URDF (`ZEROG_URDF`, default zerog's KR210) as
//!   constants, so the firmware needs no parser; the identified parameters (13 per link) and
//!   gravity can replace the URDF's at init ([`zerog_model_f32_init_parameters`]).
//! - **Controllers**: PD+, variable structure, cascaded PD+ and computed torque, in `f32` (for
//!   a Cortex-M4F, whose FPU has no `f64`) and `f64`, each with `init`, `step`, `reset`,
//!   `set_time` and `set_desired`, over a hold, quintic, Fourier or externally fed reference.
//! - **Memory**: every object lives in storage the caller owns (a `static` or a stack
//!   variable of a type the header defines); nothing allocates.
//! - **Errors**: every pointer is checked (null, alignment), every object carries a tag so an
//!   uninitialised one is refused, and every outcome is a [`ZerogStatus`]. No function
//!   panics: the firmware check links every one of them into an ARM image and finds no panic
//!   machinery in it.
//!
//! The Rust API (the same functions the C ABI wraps) serves the reference tool and the tests.
#![no_std]
#![warn(missing_docs)]
#![allow(clippy::missing_safety_doc)] // each extern fn's `# Safety` is in its doc comment

// Hosted targets (the tests, the reference tool, the host C test) take their panic runtime from
// std, which those binaries link anyway; bare-metal targets get the handler below. Nothing in
// this crate uses std.
#[cfg(not(target_os = "none"))]
extern crate std;

mod cascade;
mod computed_torque;
mod controller;
mod dimensions;
// Written by src/bin/generate, not by hand (and not reformatted: the freshness test compares it
// with the generator's output).
#[rustfmt::skip]
mod generated_abi;
mod generated_model;
mod law;
mod model;
mod pd_plus;
mod pointer;
mod reference;
mod safety;
mod status;
mod storage;
mod variable_structure;

pub use cascade::*;
pub use computed_torque::*;
pub use controller::{FfiController, ZerogGravityMode, gravity_mode};
pub use dimensions::*;
pub use generated_abi::*;
pub use generated_model::{
    CHAIN, GENERATED_DOF, GRAVITY, JOINT_NAMES, ROBOT_NAME, URDF_SOURCE, generated_model,
    model_with_parameters,
};
pub use law::{FfiLaw, LAWS, LawDescription, LawEntry, MODEL_WORDS};
pub use model::*;
pub use pd_plus::*;
pub use reference::*;
pub use safety::*;
pub use status::*;
pub use storage::*;
pub use variable_structure::*;

/// No API function can reach this (see the crate docs); if a future change made one reach it,
/// the firmware check fails, and a firmware that got here anyway stops in a loop its watchdog
/// sees rather than running on.
#[cfg(target_os = "none")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {
        core::hint::spin_loop();
    }
}
