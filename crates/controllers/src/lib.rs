#![no_std]
//! Joint controllers (in progress).
