//! The opaque storage sizes of the header are `a + b · ZEROG_DOF` words. This checks that the
//! formulas hold for every joint count from 1 to 12, so changing ZEROG_DOF needs no new
//! numbers, and that they waste no more than the slack storage.rs documents.

use zerog_controllers::{CascadeLaw, ComputedTorqueLaw, PdPlusLaw, VariableStructureLaw};
use zerog_ffi::*;

fn words<V>() -> usize {
    size_of::<Slot<V>>().div_ceil(8)
}

/// (name, words needed at `N` joints, the header's formula at `N`).
fn objects<const N: usize>() -> [(&'static str, usize, usize); 10] {
    // The header's constants are for ZEROG_DOF; rescale their formula to N.
    let at = |words_at_dof: usize, per_joint: usize| {
        words_at_dof - per_joint * ZEROG_DOF + per_joint * N
    };
    [
        (
            "model f64",
            words::<FfiModel<f64, N>>(),
            at(ZEROG_MODEL_F64_WORDS, 74),
        ),
        (
            "model f32",
            words::<FfiModel<f32, N>>(),
            at(ZEROG_MODEL_F32_WORDS, 38),
        ),
        (
            "pd+ f64",
            words::<FfiController<f64, PdPlusLaw<f64, N>, N>>(),
            at(ZEROG_PD_PLUS_F64_WORDS, 95),
        ),
        (
            "pd+ f32",
            words::<FfiController<f32, PdPlusLaw<f32, N>, N>>(),
            at(ZEROG_PD_PLUS_F32_WORDS, 49),
        ),
        (
            "vs f64",
            words::<FfiController<f64, VariableStructureLaw<f64, N>, N>>(),
            at(ZEROG_VS_F64_WORDS, 97),
        ),
        (
            "vs f32",
            words::<FfiController<f32, VariableStructureLaw<f32, N>, N>>(),
            at(ZEROG_VS_F32_WORDS, 50),
        ),
        (
            "cascade f64",
            words::<FfiController<f64, CascadeLaw<f64, N>, N>>(),
            at(ZEROG_CASCADE_F64_WORDS, 99),
        ),
        (
            "cascade f32",
            words::<FfiController<f32, CascadeLaw<f32, N>, N>>(),
            at(ZEROG_CASCADE_F32_WORDS, 51),
        ),
        (
            "computed torque f64",
            words::<FfiController<f64, ComputedTorqueLaw<f64, N>, N>>(),
            at(ZEROG_COMPUTED_TORQUE_F64_WORDS, 95),
        ),
        (
            "computed torque f32",
            words::<FfiController<f32, ComputedTorqueLaw<f32, N>, N>>(),
            at(ZEROG_COMPUTED_TORQUE_F32_WORDS, 49),
        ),
    ]
}

fn check<const N: usize>() {
    for (name, needed, given) in objects::<N>() {
        assert!(
            given >= needed,
            "{name} at {N} joints needs {needed} words, the formula gives {given}"
        );
        // The documented slack is 8 + 2 per joint; the fit itself wastes at most 3.
        let slack = 8 + 2 * N + 3;
        assert!(
            given - needed <= slack,
            "{name} at {N} joints: {given} words for {needed}: refit the formula"
        );
    }
}

#[test]
fn storage_formulas_fit_one_to_twelve_joints() {
    check::<1>();
    check::<2>();
    check::<3>();
    check::<4>();
    check::<5>();
    check::<6>();
    check::<7>();
    check::<8>();
    check::<9>();
    check::<10>();
    check::<11>();
    check::<12>();
}
