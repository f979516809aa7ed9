//! (to be written: see src/lib.rs for the layering)
