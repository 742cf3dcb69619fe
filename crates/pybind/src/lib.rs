//! `zerog._native`, the compiled core of the `zerog` Python package: the dynamics model over
//! numpy arrays, experiment records, identification and the controllers. The pure-Python package `zerog`
//! re-exports it with type stubs (`python/zerog`).
//!
//! Conventions at the boundary: arrays in are float64 (others converted, non-numbers refused),
//! of shape `(dof,)` for one state or `(T, dof)` for a batch; errors are Python exceptions
//! that name the argument and the expected shape; no Rust panic reaches Python.

mod algorithms;
mod arrays;
mod controllers;
mod dispatch;
mod errors;
mod experiment_inputs;
mod identify;
mod law_classes;
mod model;
mod records;
mod references;
#[cfg(unix)]
mod servo_loop;

use pyo3::prelude::*;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("MAX_DOF", dispatch::MAX_DOF)?;
    m.add("DEFAULT_ROBOT_URDF", zerog_dynamics::DEFAULT_ROBOT_URDF)?;
    let drives = zerog_controllers::DEFAULT_ROBOT_DRIVES;
    let table = pyo3::types::PyDict::new(m.py());
    table.set_item("armature", drives.armature.to_vec())?;
    table.set_item("frictionloss", drives.coulomb.to_vec())?;
    table.set_item("damping", drives.viscous.to_vec())?;
    table.set_item("torque_limit", drives.torque_limit.to_vec())?;
    m.add("DEFAULT_ROBOT_DRIVES", table)?;
    m.add("PARAMETER_NAMES", zerog_dynamics::PARAMETER_NAMES.to_vec())?;
    errors::register(m)?;
    m.add_class::<model::PyModel>()?;
    m.add_class::<records::PyRecordWriter>()?;
    m.add_class::<references::PyReference>()?;
    m.add_class::<references::PyFourierTrajectory>()?;
    m.add_class::<references::PyQuinticMove>()?;
    m.add_class::<references::PyHold>()?;
    m.add("MAX_HARMONICS", references::MAX_HARMONICS)?;
    m.add_class::<controllers::PyStatus>()?;
    m.add_class::<controllers::PyController>()?;
    controllers::add_law_classes(m)?;
    // Set, not added: `add_function` would list this test aid in `__all__`.
    m.setattr(
        "_law_stubs",
        wrap_pyfunction!(controllers::law_stubs_text, m)?,
    )?;
    #[cfg(unix)]
    m.add_class::<servo_loop::PyServoLoop>()?;
    #[cfg(unix)]
    m.add_function(wrap_pyfunction!(servo_loop::mj_step_controls, m)?)?;
    m.add_class::<identify::PyExperiment>()?;
    m.add_class::<experiment_inputs::PyDrives>()?;
    m.add_class::<experiment_inputs::PyClockReport>()?;
    m.add_class::<identify::PyIdentification>()?;
    m.add_class::<identify::PyEstimate>()?;
    m.add_class::<identify::PyConsistentEstimate>()?;
    m.add_class::<identify::PyPredictionErrors>()?;
    m.add_class::<identify::PyExcitationDesign>()?;
    m.add_class::<identify::PyIdentifyWarning>()?;
    m.add_function(wrap_pyfunction!(identify::identify, m)?)?;
    m.add_function(wrap_pyfunction!(identify::design_excitation_trajectory, m)?)?;
    m.add_function(wrap_pyfunction!(identify::physical_consistency_report, m)?)?;
    m.add_function(wrap_pyfunction!(identify::excitation_limits, m)?)?;
    m.add_function(wrap_pyfunction!(records::read_record, m)?)?;
    m.add_function(wrap_pyfunction!(records::write_record, m)?)?;
    m.add_function(wrap_pyfunction!(records::read_csv, m)?)?;
    m.add_function(wrap_pyfunction!(records::write_csv, m)?)?;
    m.add_function(wrap_pyfunction!(records::urdf_sha256, m)?)?;
    Ok(())
}
