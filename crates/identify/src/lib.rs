//! Identification (in progress).
