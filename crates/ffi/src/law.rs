//! The one description of each control law of the C ABI, from which
//! `crates/ffi/src/bin/generate` writes `src/generated_abi.rs`: the law's storage types, their
//! sizes, tags and its six `extern "C"` functions per scalar type. A law's own file gives its
//! C gains struct and an [`FfiLaw`] implementation; the list [`LAWS`] names every law once.
//!
//! Generated plain Rust rather than a macro: cbindgen reads the sources without expanding
//! macros, so the header can only list functions that are written out.

use core::mem::size_of;

use zerog_controllers::ControlLaw;
use zerog_dynamics::{Model, ModelError, Real};

use crate::controller::FfiController;
use crate::dimensions::ZEROG_DOF;
use crate::model::FfiModel;
use crate::status::ZerogStatus;
use crate::storage::{ResultSlot, Slot};
use crate::{CascadeAbi, ComputedTorqueAbi, PdPlusAbi, VsAbi};

/// A control law as the C ABI offers it.
pub trait FfiLaw {
    /// The C description of the gains (`#[repr(C)]`), in `T`.
    type Gains<T: Real>;
    /// The law the gains make.
    type Law<T: Real>: ControlLaw<T, ZEROG_DOF>;
    /// The names and documentation of its C functions.
    const DESCRIPTION: LawDescription;
    /// The law for `gains`, checked; a bad field is `ZEROG_STATUS_INVALID_CONFIG` or
    /// `ZEROG_STATUS_UNKNOWN_ENUM_VALUE`.
    fn law<T: Real>(gains: &Self::Gains<T>) -> Result<Self::Law<T>, ZerogStatus>;
}

/// What the generator needs to write a law's C functions.
#[derive(Clone, Copy, Debug)]
pub struct LawDescription {
    /// The functions' stem: `zerog_{name}_f64_init`, and the size constants'
    /// `ZEROG_{NAME}_F64_WORDS`.
    pub name: &'static str,
    /// The types' stem: the storage `Zerog{Type}F64`, the gains `Zerog{Type}Gains`, the
    /// [`FfiLaw`] implementation `{Type}Abi`.
    pub type_name: &'static str,
    /// What the storage holds, after "a": `"PD+ controller"`.
    pub noun: &'static str,
    /// The first six bytes of the storage tags (two ASCII letters after `"zerog"`); the last
    /// byte is the scalar's size, so `f64` and `f32` storage differ.
    pub tag: u64,
}

/// A law's description and its storage sizes as measured here, in 64-bit words.
#[derive(Clone, Copy, Debug)]
pub struct LawEntry {
    /// The description.
    pub description: LawDescription,
    /// Words of its `f64` storage.
    pub words_f64: usize,
    /// Words of its `f32` storage.
    pub words_f32: usize,
}

impl LawEntry {
    const fn of<L: FfiLaw>() -> Self {
        Self {
            description: L::DESCRIPTION,
            words_f64: controller_words::<f64, L::Law<f64>>(),
            words_f32: controller_words::<f32, L::Law<f32>>(),
        }
    }
}

/// Every control law of the C ABI, in the header's order.
pub const LAWS: [LawEntry; 4] = [
    LawEntry::of::<PdPlusAbi>(),
    LawEntry::of::<VsAbi>(),
    LawEntry::of::<CascadeAbi>(),
    LawEntry::of::<ComputedTorqueAbi>(),
];

/// Words of the `f64` and `f32` model storage, as measured here.
pub const MODEL_WORDS: (usize, usize) = (model_words::<f64>(), model_words::<f32>());

const fn words(bytes: usize) -> usize {
    bytes.div_ceil(size_of::<u64>())
}

const fn larger(a: usize, b: usize) -> usize {
    if a > b { a } else { b }
}

/// What a model construction writes into storage: the value with its tag, or, while it
/// runs, the constructor's `Result` (see `storage::initialise_from`).
const fn model_words<T: Real>() -> usize {
    words(larger(
        size_of::<Slot<FfiModel<T>>>(),
        size_of::<ResultSlot<Model<T, ZEROG_DOF>, ModelError>>(),
    ))
}

/// As [`model_words`] for a controller, whose init without a model object builds the model
/// in the controller's storage first.
const fn controller_words<T: Real, L: ControlLaw<T, ZEROG_DOF>>() -> usize {
    words(larger(
        size_of::<Slot<FfiController<T, L>>>(),
        size_of::<ResultSlot<Model<T, ZEROG_DOF>, ModelError>>(),
    ))
}
