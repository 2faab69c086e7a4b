//! Sweeps that scale past one machine. A sweep is a full, ordered list of work items named by
//! keys (from its parameters) and a function from an item to its result; a [`Shard`] `I/N`
//! runs the items it owns ([`Shard::owns`]) and appends one JSON line per item
//! ([`lines::Run`]); [`lines::read`] and [`lines::Lines::merge`] put the shards' lines back
//! into the full list of results, from which the sweep's table and plot are made exactly as
//! an unsharded run makes them.
//!
//! The scheduler only supplies the index: `--shard I/N` wins, else Slurm's
//! `SLURM_ARRAY_TASK_ID` with `SLURM_ARRAY_TASK_COUNT`, else a Kubernetes Indexed Job's
//! `JOB_COMPLETION_INDEX` with `--shards N` ([`resolve`]).
//!
//! ```
//! use experiments::shard::{Shard, resolve};
//! let shard = Shard::parse("1/3").unwrap();
//! let mine: Vec<usize> = (0..8).filter(|&i| shard.owns(i)).collect();
//! assert_eq!(mine, [1, 4, 7]);
//! let slurm = |k: &str| match k {
//!     "SLURM_ARRAY_TASK_ID" => Some("2".to_string()),
//!     "SLURM_ARRAY_TASK_COUNT" => Some("4".to_string()),
//!     _ => None,
//! };
//! assert_eq!(resolve(None, None, &slurm).unwrap().unwrap().0, Shard::parse("2/4").unwrap());
//! assert!(Shard::parse("3/3").is_err());
//! ```

pub mod float;
pub mod lines;

use std::fmt;

/// Part `index` of `count` of a sweep's items.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which part, `0 ≤ index < count`.
    pub index: usize,
    /// How many parts.
    pub count: usize,
}

impl Shard {
    /// The whole sweep: one part.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parses `I/N` (decimal digits only, `0 ≤ I < N`); the error is one line that quotes
    /// the text.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let fail = |why: &str| format!("--shard `{text}`: {why}");
        let Some((i, n)) = text.split_once('/') else {
            return Err(fail("expected I/N, e.g. 0/4"));
        };
        let count = number(n).map_err(|why| fail(&format!("the count {why}")))?;
        let index = number(i).map_err(|why| fail(&format!("the index {why}")))?;
        Shard::new(index, count).map_err(|why| fail(&why))
    }

    fn new(index: usize, count: usize) -> Result<Shard, String> {
        if count == 0 {
            return Err("the count must be at least 1".into());
        }
        if index >= count {
            return Err(format!(
                "the index must be below the count (0 to {})",
                count - 1
            ));
        }
        Ok(Shard { index, count })
    }

    /// Whether item `item` of the full, ordered item list is this shard's. Items are dealt
    /// round-robin, so each shard gets a mix of a sweep's families and seeds (whose costs
    /// differ far more than neighbouring items' do).
    pub fn owns(&self, item: usize) -> bool {
        item % self.count == self.index
    }

    /// Whether this is the whole sweep.
    pub fn is_whole(&self) -> bool {
        self.count == 1
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Where a shard's index came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// `--shard I/N`.
    Argument,
    /// A Slurm job array.
    Slurm,
    /// A Kubernetes Indexed Job.
    Kubernetes,
}

impl fmt::Display for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Source::Argument => "--shard",
            Source::Slurm => "SLURM_ARRAY_TASK_ID",
            Source::Kubernetes => "JOB_COMPLETION_INDEX",
        })
    }
}

/// Digits only: `usize::from_str` would also take a sign.
fn number(text: &str) -> Result<usize, String> {
    if text.is_empty() || !text.bytes().all(|b| b.is_ascii_digit()) {
        return Err(format!("`{text}` is not a number"));
    }
    text.parse().map_err(|_| format!("`{text}` is too large"))
}

const SLURM_ID: &str = "SLURM_ARRAY_TASK_ID";
const SLURM_COUNT: &str = "SLURM_ARRAY_TASK_COUNT";
const K8S_INDEX: &str = "JOB_COMPLETION_INDEX";

/// The shard a process runs: `--shard I/N` (`shard`) wins; else `SLURM_ARRAY_TASK_ID` of
/// `SLURM_ARRAY_TASK_COUNT`; else `JOB_COMPLETION_INDEX` of `--shards N` (`shards`); else
/// none. `env` reads a variable (an empty value counts as unset). Malformed or inconsistent
/// values are a one-line error naming the argument or variable.
pub fn resolve(
    shard: Option<&str>,
    shards: Option<&str>,
    env: &dyn Fn(&str) -> Option<String>,
) -> Result<Option<(Shard, Source)>, String> {
    let shards = shards
        .map(|n| {
            number(n)
                .and_then(|n| (n > 0).then_some(n).ok_or("must be at least 1".into()))
                .map_err(|why| format!("--shards {n}: {why}"))
        })
        .transpose()?;
    let var = |name: &str| env(name).filter(|v| !v.is_empty());
    let disagree = |count: usize, what: String| match shards {
        Some(n) if n != count => Err(format!("--shards {n} disagrees with {what}")),
        _ => Ok(()),
    };
    if let Some(text) = shard {
        let s = Shard::parse(text)?;
        disagree(s.count, format!("--shard {text}"))?;
        return Ok(Some((s, Source::Argument)));
    }
    match (var(SLURM_ID), var(SLURM_COUNT)) {
        (Some(id), Some(count)) => {
            let index = number(&id).map_err(|why| format!("{SLURM_ID}={id}: {why}"))?;
            let n = number(&count).map_err(|why| format!("{SLURM_COUNT}={count}: {why}"))?;
            disagree(n, format!("{SLURM_COUNT}={count}"))?;
            let s = Shard::new(index, n).map_err(|_| {
                format!(
                    "{SLURM_ID}={id} is not below {SLURM_COUNT}={count}: number the array from 0 (#SBATCH --array=0-{})",
                    n.saturating_sub(1)
                )
            })?;
            return Ok(Some((s, Source::Slurm)));
        }
        (Some(id), None) => return Err(format!("{SLURM_ID}={id} is set but {SLURM_COUNT} is not")),
        (None, Some(count)) => {
            return Err(format!(
                "{SLURM_COUNT}={count} is set but {SLURM_ID} is not"
            ));
        }
        (None, None) => {}
    }
    if let Some(text) = var(K8S_INDEX) {
        let index = number(&text).map_err(|why| format!("{K8S_INDEX}={text}: {why}"))?;
        let Some(n) = shards else {
            return Err(format!(
                "{K8S_INDEX}={text} needs --shards N (the Indexed Job's completions)"
            ));
        };
        let s = Shard::new(index, n)
            .map_err(|_| format!("{K8S_INDEX}={text} is not below --shards {n}"))?;
        return Ok(Some((s, Source::Kubernetes)));
    }
    match shards {
        Some(n) => Err(format!(
            "--shards {n} needs an index: --shard I/{n}, {SLURM_ID} or {K8S_INDEX}"
        )),
        None => Ok(None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(pairs: &'static [(&'static str, &'static str)]) -> impl Fn(&str) -> Option<String> {
        move |k| {
            pairs
                .iter()
                .find(|(name, _)| *name == k)
                .map(|(_, v)| v.to_string())
        }
    }

    #[test]
    fn parses_i_of_n_and_refuses_anything_else() {
        assert_eq!(Shard::parse("2/5").unwrap(), Shard { index: 2, count: 5 });
        assert_eq!(Shard::parse("0/1").unwrap(), Shard::WHOLE);
        for (text, why) in [
            ("3/3", "below the count (0 to 2)"),
            ("0/0", "at least 1"),
            ("1-3", "expected I/N"),
            ("+1/3", "index `+1` is not a number"),
            ("1/ 3", "count ` 3` is not a number"),
            ("-1/3", "not a number"),
            ("a/b", "count `b` is not a number"),
            ("1/3/4", "count `3/4` is not a number"),
            ("", "expected I/N"),
            ("1/99999999999999999999999", "too large"),
        ] {
            let e = Shard::parse(text).unwrap_err();
            assert!(e.contains(why) && !e.contains('\n'), "{text}: {e}");
        }
    }

    #[test]
    fn every_item_has_exactly_one_owner() {
        for count in 1..6 {
            for item in 0..40 {
                let owners = (0..count)
                    .filter(|&index| Shard { index, count }.owns(item))
                    .count();
                assert_eq!(owners, 1);
            }
        }
    }

    #[test]
    fn the_argument_wins_then_slurm_then_kubernetes() {
        let both = env(&[
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
            ("JOB_COMPLETION_INDEX", "3"),
        ]);
        let got = |shard, shards, e: &dyn Fn(&str) -> Option<String>| {
            resolve(shard, shards, e)
                .unwrap()
                .map(|(s, src)| (s.to_string(), src))
        };
        assert_eq!(
            got(Some("0/4"), None, &both),
            Some(("0/4".into(), Source::Argument))
        );
        assert_eq!(got(None, None, &both), Some(("1/2".into(), Source::Slurm)));
        let k8s = env(&[("JOB_COMPLETION_INDEX", "3")]);
        assert_eq!(
            got(None, Some("4"), &k8s),
            Some(("3/4".into(), Source::Kubernetes))
        );
        assert_eq!(got(None, None, &env(&[])), None);
        // An empty variable is unset.
        assert_eq!(got(None, None, &env(&[("SLURM_ARRAY_TASK_ID", "")])), None);
    }

    /// `--shard`, `--shards`, the environment, and what the error says.
    type Case = (
        Option<&'static str>,
        Option<&'static str>,
        &'static [(&'static str, &'static str)],
        &'static str,
    );

    #[test]
    fn inconsistent_or_malformed_values_name_what_is_wrong() {
        let cases: [Case; 9] = [
            (
                None,
                None,
                &[("SLURM_ARRAY_TASK_ID", "1")],
                "SLURM_ARRAY_TASK_COUNT is not",
            ),
            (
                None,
                None,
                &[("SLURM_ARRAY_TASK_COUNT", "4")],
                "SLURM_ARRAY_TASK_ID is not",
            ),
            (
                None,
                None,
                &[
                    ("SLURM_ARRAY_TASK_ID", "x"),
                    ("SLURM_ARRAY_TASK_COUNT", "4"),
                ],
                "SLURM_ARRAY_TASK_ID=x: `x` is not a number",
            ),
            (
                None,
                None,
                &[
                    ("SLURM_ARRAY_TASK_ID", "4"),
                    ("SLURM_ARRAY_TASK_COUNT", "4"),
                ],
                "--array=0-3",
            ),
            (
                None,
                Some("3"),
                &[
                    ("SLURM_ARRAY_TASK_ID", "1"),
                    ("SLURM_ARRAY_TASK_COUNT", "4"),
                ],
                "--shards 3 disagrees with SLURM_ARRAY_TASK_COUNT=4",
            ),
            (
                None,
                None,
                &[("JOB_COMPLETION_INDEX", "2")],
                "needs --shards N",
            ),
            (
                None,
                Some("2"),
                &[("JOB_COMPLETION_INDEX", "2")],
                "not below --shards 2",
            ),
            (None, Some("3"), &[], "--shards 3 needs an index"),
            (
                Some("1/3"),
                Some("4"),
                &[],
                "--shards 4 disagrees with --shard 1/3",
            ),
        ];
        for (shard, shards, vars, why) in cases {
            let e = resolve(shard, shards, &env(vars)).unwrap_err();
            assert!(e.contains(why) && !e.contains('\n'), "{vars:?}: {e}");
        }
        let e = resolve(None, Some("0"), &env(&[])).unwrap_err();
        assert!(e.contains("--shards 0: must be at least 1"), "{e}");
    }
}
