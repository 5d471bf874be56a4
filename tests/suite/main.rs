//! Integration tests of generated models.
mod design_example;
