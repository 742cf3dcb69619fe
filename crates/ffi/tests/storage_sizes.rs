//! The opaque storage sizes of the header are the sizes of the values they hold, measured
//! (`zerog_ffi::LAWS`, `MODEL_WORDS`), never fitted: each storage holds its value and wastes
//! nothing on this machine.

use zerog_controllers::{CascadeLaw, ComputedTorqueLaw, PdPlusLaw, VariableStructureLaw};
use zerog_ffi::*;

fn words<V>() -> usize {
    size_of::<Slot<V>>().div_ceil(8)
}

/// (name, words its value needs, the header's words, the measured words).
fn objects() -> [(&'static str, usize, usize, usize); 10] {
    let [pd, vs, cascade, ct] = LAWS;
    [
        (
            "model f64",
            words::<FfiModel<f64>>(),
            ZEROG_MODEL_F64_WORDS,
            MODEL_WORDS.0,
        ),
        (
            "model f32",
            words::<FfiModel<f32>>(),
            ZEROG_MODEL_F32_WORDS,
            MODEL_WORDS.1,
        ),
        (
            "pd+ f64",
            words::<FfiController<f64, PdPlusLaw<f64, ZEROG_DOF>>>(),
            ZEROG_PD_PLUS_F64_WORDS,
            pd.words_f64,
        ),
        (
            "pd+ f32",
            words::<FfiController<f32, PdPlusLaw<f32, ZEROG_DOF>>>(),
            ZEROG_PD_PLUS_F32_WORDS,
            pd.words_f32,
        ),
        (
            "vs f64",
            words::<FfiController<f64, VariableStructureLaw<f64, ZEROG_DOF>>>(),
            ZEROG_VS_F64_WORDS,
            vs.words_f64,
        ),
        (
            "vs f32",
            words::<FfiController<f32, VariableStructureLaw<f32, ZEROG_DOF>>>(),
            ZEROG_VS_F32_WORDS,
            vs.words_f32,
        ),
        (
            "cascade f64",
            words::<FfiController<f64, CascadeLaw<f64, ZEROG_DOF>>>(),
            ZEROG_CASCADE_F64_WORDS,
            cascade.words_f64,
        ),
        (
            "cascade f32",
            words::<FfiController<f32, CascadeLaw<f32, ZEROG_DOF>>>(),
            ZEROG_CASCADE_F32_WORDS,
            cascade.words_f32,
        ),
        (
            "computed torque f64",
            words::<FfiController<f64, ComputedTorqueLaw<f64, ZEROG_DOF>>>(),
            ZEROG_COMPUTED_TORQUE_F64_WORDS,
            ct.words_f64,
        ),
        (
            "computed torque f32",
            words::<FfiController<f32, ComputedTorqueLaw<f32, ZEROG_DOF>>>(),
            ZEROG_COMPUTED_TORQUE_F32_WORDS,
            ct.words_f32,
        ),
    ]
}

#[test]
fn storage_sizes_are_the_measured_sizes_of_their_values() {
    for (name, needed, given, measured) in objects() {
        assert!(
            given >= needed,
            "{name}: needs {needed} words, the header gives {given}"
        );
        assert_eq!(
            given, measured,
            "{name}: the header gives {given} words, the value measures {measured}: regenerate src/generated_abi.rs"
        );
    }
}
