//! Integration tests of `ocp!` used as a user crate would: the models under test live here.
#![allow(missing_docs)]

pub mod models;
