//! The taskmap language interface: an instruction becomes a Semantic Topology written by a
//! language model, and only a topology the validator accepts goes on.
//!
//! In the map (`ARCHITECTURE.md`) it sits above `semantics` (it needs the validator, not the controller), beside `sim`, below the `taskmap`
//! binary; model output reaches nothing but the validator until it validates.
//!
//! Prompts for the paper's conditions R and G are assembled from versioned templates, the
//! semantic world description and the topology JSON Schema ([`prompt`], [`geometry`]); a
//! client speaks to any OpenAI-compatible chat-completions endpoint ([`client`]); every call
//! is appended to a replayable JSONL log ([`log`]); replies are extracted ([`extract`]),
//! validated and repaired from the validator's diagnostics ([`plan`]); and [`e1`] holds the
//! E1 suite, its oracle and the deterministic scorer.
//!
//! ```
//! use planner::client::{CallError, ChatModel, ChatRequest, Reply};
//! use planner::plan::{PlanOptions, plan};
//!
//! /// A model that always answers with the same text.
//! struct Canned(&'static str);
//! impl ChatModel for Canned {
//!     fn name(&self) -> &str { "canned" }
//!     fn endpoint(&self) -> &str { "memory" }
//!     fn complete(&self, _: &ChatRequest) -> Result<Reply, CallError> {
//!         Ok(Reply { content: self.0.into(), structured: false, attempts: 1, latency: Default::default() })
//!     }
//! }
//!
//! let scenes = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../sim/scenes");
//! let catalog = semantics::catalog::Catalog::load(&scenes.join("stacking.catalog.json"), &robots::shipped("panda").expect("the shipped Panda")).unwrap();
//! let reply = r#"Here it is: {"entities": [{"id": "r", "ref": "red_block"}, {"id": "t", "ref": "table"}],
//!   "relations": [{"id": "lift", "type": "CLEAR_SUPPORT",
//!     "subject": {"entity": "r", "feature": "bottom_center"}, "reference": {"entity": "t", "feature": "top"}}],
//!   "phases": [{"name": "lift", "active": ["lift"]}]}"#;
//! let planned = plan(&Canned(reply), &catalog, "lift the red block", PlanOptions::default(), None);
//! assert!(planned.typed().is_some());
//! assert_eq!(planned.rounds, 0);
//!
//! // Hallucinated output never yields a typed topology, however many rounds it gets.
//! let bad = plan(&Canned("{\"entities\": [{\"id\": \"x\", \"ref\": \"blue_cube\"}]}"), &catalog, "…", PlanOptions::default(), None);
//! assert!(bad.typed().is_none());
//! assert_eq!(bad.rounds, 2);
//! ```

pub mod client;
pub mod e1;
pub mod extract;
pub mod geometry;
pub mod log;
pub mod plan;
pub mod prompt;
