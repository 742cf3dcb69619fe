//! The compile-time sizes of the ABI. The header turns each into a `#define`, so C code can size
//! its arrays and the opaque storage without calling anything.

/// Joints of the model and of every controller: the length of every joint array of the API.
/// Must equal the generated model's joint count (the build fails with a message if not); for
/// another arm, change it here, rerun the generator of `src/generated_abi.rs` (the storage
/// sizes depend on it) and regenerate `include/zerog.h`.
pub const ZEROG_DOF: usize = 6;

/// Harmonics of the Fourier reference (eq. 10): the second dimension of its coefficient arrays.
pub const ZEROG_FOURIER_HARMONICS: usize = 5;

/// Parameters per link, `m, mx, my, mz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz, Ia, fc, fv` (docs/ARCHITECTURE.md).
pub const ZEROG_PARAMETERS_PER_LINK: usize = 13;

const _: () = assert!(ZEROG_PARAMETERS_PER_LINK == zerog_dynamics::PARAMETERS_PER_LINK);
const _: () = assert!(ZEROG_DOF <= zerog_controllers::JointMask::CAPACITY);

/// `ZerogStepReport::fault_joint` when the fault concerns no joint (or there is none).
pub const ZEROG_NO_JOINT: u32 = u32::MAX;

/// `ZEROG_DOF` as the library was built: firmware can check at startup that it links the
/// library its header describes.
#[unsafe(no_mangle)]
pub extern "C" fn zerog_dof() -> u32 {
    ZEROG_DOF as u32
}
