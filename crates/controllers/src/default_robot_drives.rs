//! The drives of zerog's default robot, the KUKA KR 210 L150, whose URDF has none: the one
//! table of them, which the controllers' closed-loop tests (their true plant), the C ABI's
//! reference run and the Python MuJoCo plant (`zerog.mujoco.DEFAULT_ROBOT_DRIVES`, through
//! `zerog._native`) read.
//!
//! Orders of magnitude for a 210 kg-payload arm: armature = rotor inertia × gear ratio²
//! (3e-3 kg m² × 220² ≈ 150 kg m² on the main axes, 3e-4 × 100² = 3 kg m² on A6), Coulomb
//! friction a few % of the joints' rated torques, viscous friction of the same order per
//! rad/s, and torque limits of that size of motor (the URDF's effort limits are unknown).

/// Per-joint drive parameters of an arm, base to tip.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveTable<const N: usize> {
    /// Reflected rotor inertia `Ia` [kg m²].
    pub armature: [f64; N],
    /// Coulomb (dry) friction `fc` [N m].
    pub coulomb: [f64; N],
    /// Viscous friction `fv` [N m s/rad].
    pub viscous: [f64; N],
    /// Torque limits [N m].
    pub torque_limit: [f64; N],
}

/// The default robot's drives.
pub const DEFAULT_ROBOT_DRIVES: DriveTable<6> = DriveTable {
    armature: [150.0, 150.0, 80.0, 12.0, 12.0, 3.0],
    coulomb: [400.0, 400.0, 250.0, 40.0, 40.0, 25.0],
    viscous: [300.0, 300.0, 150.0, 25.0, 25.0, 15.0],
    torque_limit: [20e3, 25e3, 12e3, 2e3, 2e3, 1.2e3],
};
