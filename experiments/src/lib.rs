//! The paper's experiments and the benchmarks, as library functions the `taskmap` binary
//! calls and prints.
//!
//! In the map (`ARCHITECTURE.md`) this crate sits above `sim`: E2 ([`e2`], relation geometry
//! and composition on the registered forms alone) and the form and control-step benchmarks
//! ([`mod@bench`]) need no simulator and build without MuJoCo (`--no-default-features`); the
//! closed-loop experiments — the coordinate-lock ablation ([`ablation`]), Table V
//! ([`reuse`]), E3 ([`e3`]) and the simulation benchmark ([`bench_sim`]) — run sessions of
//! [`sim`] and come with the default feature `mujoco`. Each sweep can draw its plot ([`plot`]),
//! and the closed-loop sweeps are lists of items that [`shard`] splits over processes or
//! machines and merges back into the same tables.
//!
//! ```
//! let forms = [relations::registry::form("line_coincidence").unwrap()];
//! let rows = experiments::e2::invariance::run(&forms, 1, 2);
//! assert!(rows[0].pass, "{rows:?}");
//! assert_eq!(rows[0].rank, (4, 4));
//! ```

pub mod bench;
pub mod e2;
pub mod geometry;
pub mod plot;
pub mod shard;

#[cfg(feature = "mujoco")]
pub mod ablation;
#[cfg(feature = "mujoco")]
pub mod bench_sim;
#[cfg(feature = "mujoco")]
pub mod e3;
#[cfg(feature = "mujoco")]
pub mod reuse;
#[cfg(feature = "mujoco")]
pub mod stress;
