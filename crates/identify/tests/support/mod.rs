//! Data sets shared by the integration tests: the real TX40 log and a simulated Panda.
#![allow(dead_code)] // each test binary uses part of it

pub mod panda;
pub mod tx40;
