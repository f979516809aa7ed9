//! The solver against independent references: closed forms (kernel), published
//! and analytic results (steady, unsteady, the atmosphere and compressibility), and the fast evaluation against the
//! direct sum (a second method of ours).

mod common;

mod compressibility;
mod controls;
mod encounter;
mod fast_vs_direct;
mod gust;
mod hinge;
mod junction;
mod kernel;
mod sideslip;
mod spanwise;
mod steady;
mod stepping;
mod unsteady;
