//! The deterministic E1 scorer. It compares relation content, not the ids the model chose;
//! oracle bindings are required subsets; parameter and activation-order mismatches are
//! errors; every scheduled call stays in the denominator.

use std::collections::{BTreeMap, BTreeSet};

use semantics::topology::{Binding, Relation, Topology};
use serde::Serialize;

use super::suite::{Item, OracleBinding, OracleRelation, Profile, Suite};
use crate::geometry::{Constrained, Freedom, GeometricSpec};
use crate::log::CallRecord;
use crate::prompt::Condition;

/// Error classes, in the order that picks an item's primary error.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ErrorClass {
    /// No response within the time limit (timeout, failed call, or never run).
    MissingResponse,
    /// A response that is not a schema-valid topology.
    InvalidResponse,
    /// Wrong entities, features, relation types, modes, parameters or activation order.
    SharedSemantic,
    /// A missing, incomplete or contradictory geometric specification (G only).
    GeometricSpecification,
    /// A prohibited geometric commitment: a constraint the relation does not impose or a
    /// freedom it does not leave (G only).
    ProhibitedCommitment,
}

impl ErrorClass {
    /// All, in priority order.
    pub const ALL: [ErrorClass; 5] = [
        ErrorClass::MissingResponse,
        ErrorClass::InvalidResponse,
        ErrorClass::SharedSemantic,
        ErrorClass::GeometricSpecification,
        ErrorClass::ProhibitedCommitment,
    ];

    /// Label in tables.
    pub fn label(self) -> &'static str {
        match self {
            ErrorClass::MissingResponse => "missing response (timeout)",
            ErrorClass::InvalidResponse => "invalid response",
            ErrorClass::SharedSemantic => "shared-semantic error",
            ErrorClass::GeometricSpecification => "geometric-specification error",
            ErrorClass::ProhibitedCommitment => "prohibited geometric commitment",
        }
    }
}

/// One error found in a response.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Finding {
    /// Its class.
    pub class: ErrorClass,
    /// What exactly.
    pub detail: String,
}

/// The score of one scheduled call.
#[derive(Clone, Debug, Serialize)]
pub struct ItemScore {
    /// Item id.
    pub item: String,
    /// Category.
    pub category: String,
    /// Condition.
    pub condition: Condition,
    /// A reply within the limit that conforms to the condition's schema.
    pub schema_valid: bool,
    /// The shared semantic content equals the oracle.
    pub shared_exact: bool,
    /// G: the geometric specification is exact as well.
    pub geometric_exact: Option<bool>,
    /// Every error, in the order found.
    pub findings: Vec<Finding>,
}

impl ItemScore {
    /// The first error by class priority.
    pub fn primary(&self) -> Option<ErrorClass> {
        self.findings.iter().map(|f| f.class).min()
    }

    /// A critical interface error under the condition's own requirements.
    pub fn critical(&self) -> bool {
        !self.findings.is_empty()
    }
}

/// A response's relation reduced to its content: catalog names instead of ids, SI values.
#[derive(Clone, Debug, PartialEq)]
struct Content {
    kind: semantics::topology::RelationTypeName,
    subject: Option<(String, Option<String>)>,
    reference: Option<(String, Option<String>)>,
    mode: BTreeMap<String, String>,
    constraints: BTreeMap<String, f64>,
}

fn content(r: &Relation, refs: &BTreeMap<&str, &str>) -> Content {
    let bind = |b: &Option<Binding>| {
        b.as_ref().map(|b| {
            let catalog = refs
                .get(b.entity.as_str())
                .map_or_else(|| format!("?{}", b.entity), |c| c.to_string());
            (catalog, b.feature.clone())
        })
    };
    let mut mode = BTreeMap::new();
    if let Some(m) = &r.mode {
        if let Some(a) = &m.alignment {
            mode.insert("alignment".into(), a.clone());
        }
        if let Some(c) = m.command {
            mode.insert("command".into(), format!("{c:?}").to_lowercase());
        }
        if let Some(s) = &m.state {
            mode.insert("state".into(), s.clone());
        }
    }
    Content {
        kind: r.kind,
        subject: bind(&r.subject),
        reference: bind(&r.reference),
        mode,
        constraints: r
            .constraints
            .iter()
            .map(|(k, q)| (k.clone(), q.value * q.unit.to_si()))
            .collect(),
    }
}

fn binding_matches(oracle: &OracleBinding, given: &Option<(String, Option<String>)>) -> bool {
    given.as_ref().is_some_and(|(catalog, feature)| {
        *catalog == oracle.catalog
            && oracle
                .feature
                .as_ref()
                .is_none_or(|f| Some(f) == feature.as_ref())
    })
}

fn same_value(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 + 1e-9 * a.abs().max(b.abs())
}

fn parameters_match(oracle: &OracleRelation, given: &Content) -> bool {
    let expected: BTreeMap<&String, f64> = oracle
        .constraints
        .iter()
        .map(|(k, q)| (k, q.value * q.unit.to_si()))
        .collect();
    expected.len() == given.constraints.len()
        && expected.iter().all(|(k, v)| {
            given
                .constraints
                .get(*k)
                .is_some_and(|g| same_value(*v, *g))
        })
}

/// Which parts of a relation differ from the oracle's (empty: a match).
fn differences(oracle: &OracleRelation, given: &Content) -> Vec<&'static str> {
    let mut d = Vec::new();
    if oracle.kind != given.kind {
        d.push("type");
    }
    if !binding_matches(&oracle.subject, &given.subject) {
        d.push("subject");
    }
    if !binding_matches(&oracle.reference, &given.reference) {
        d.push("reference");
    }
    if oracle.mode != given.mode {
        d.push("mode");
    }
    if !parameters_match(oracle, given) {
        d.push("constraints");
    }
    d
}

fn describe(r: &OracleRelation) -> String {
    let b = |b: &OracleBinding| match &b.feature {
        Some(f) => format!("{}.{f}", b.catalog),
        None => b.catalog.clone(),
    };
    format!("{} {} → {}", r.kind.name(), b(&r.subject), b(&r.reference))
}

/// Scores one call's record (`None`: the call was scheduled but never made).
pub fn score_item(
    suite: &Suite,
    item: &Item,
    condition: Condition,
    record: Option<&CallRecord>,
    limit_s: f64,
) -> ItemScore {
    let mut score = ItemScore {
        item: item.id.clone(),
        category: item.category.clone(),
        condition,
        schema_valid: false,
        shared_exact: false,
        geometric_exact: (condition == Condition::G).then_some(false),
        findings: Vec::new(),
    };
    let missing = |detail: String| Finding {
        class: ErrorClass::MissingResponse,
        detail,
    };
    let Some(record) = record else {
        score.findings.push(missing("never called".into()));
        return score;
    };
    let reply = match (&record.response, &record.error) {
        (Some(text), _) if record.latency <= limit_s => text,
        (Some(_), _) => {
            score.findings.push(missing(format!(
                "replied after {:.0} s (limit {limit_s:.0} s)",
                record.latency
            )));
            return score;
        }
        (None, Some(e)) => {
            score.findings.push(missing(e.to_string()));
            return score;
        }
        (None, None) => {
            score.findings.push(missing("no reply recorded".into()));
            return score;
        }
    };
    let invalid = |detail: String| Finding {
        class: ErrorClass::InvalidResponse,
        detail,
    };
    let value = match crate::extract::json_object(reply) {
        Ok(v) => v,
        Err(e) => {
            score.findings.push(invalid(e.to_string()));
            return score;
        }
    };
    let (plain, specs) = crate::geometry::split(&value);
    let topology: Topology = match condition {
        Condition::R => serde_json::from_value(value.clone()),
        Condition::G => serde_json::from_value(plain),
    }
    .map_err(|e| e.to_string())
    .unwrap_or_else(|e| {
        score
            .findings
            .push(invalid(format!("does not conform to the schema: {e}")));
        Topology {
            entities: Vec::new(),
            relations: Vec::new(),
            phases: Vec::new(),
        }
    });
    if !score.findings.is_empty() {
        return score;
    }
    let mut parsed_specs: Vec<Option<GeometricSpec>> = Vec::new();
    if condition == Condition::G {
        for (i, s) in specs.iter().enumerate() {
            match s
                .as_ref()
                .map(|s| serde_json::from_value::<GeometricSpec>(s.clone()))
            {
                Some(Err(e)) => {
                    score.findings.push(invalid(format!(
                        "relations[{i}].geometry does not conform to the schema: {e}"
                    )));
                    return score;
                }
                Some(Ok(s)) => parsed_specs.push(Some(s)),
                None => parsed_specs.push(None),
            }
        }
    }
    score.schema_valid = true;
    let shared = shared_content(item, &topology, &suite.scenes[&item.scene]);
    score.shared_exact = shared.findings.is_empty();
    score.findings.extend(shared.findings);
    if condition == Condition::G {
        for (o, &r) in shared.matched.iter().enumerate() {
            let Some(r) = r else { continue };
            let oracle = &item.relations[o];
            let profile = &suite.profiles[&oracle.geometry];
            let scope: BTreeSet<String> = topology
                .phases
                .iter()
                .filter(|p| p.active.contains(&topology.relations[r].id))
                .map(|p| p.name.clone())
                .collect();
            let what = describe(oracle);
            score.findings.extend(
                geometric(profile, parsed_specs[r].as_ref(), &scope)
                    .into_iter()
                    .map(|mut f| {
                        f.detail = format!("{what}: {}", f.detail);
                        f
                    }),
            );
        }
        score.geometric_exact = Some(score.findings.is_empty());
    }
    score
}

struct Shared {
    findings: Vec<Finding>,
    /// For each oracle relation, the index of the response relation matched to it.
    matched: Vec<Option<usize>>,
}

fn shared_content(item: &Item, topology: &Topology, scene: &BTreeSet<String>) -> Shared {
    let semantic = |detail: String| Finding {
        class: ErrorClass::SharedSemantic,
        detail,
    };
    let refs: BTreeMap<&str, &str> = topology
        .entities
        .iter()
        .map(|e| (e.id.as_str(), e.catalog.as_str()))
        .collect();
    let contents: Vec<Content> = topology
        .relations
        .iter()
        .map(|r| content(r, &refs))
        .collect();
    let mut findings = Vec::new();
    for e in topology
        .entities
        .iter()
        .filter(|e| !scene.contains(&e.catalog))
    {
        findings.push(semantic(format!(
            "entity `{}` binds `{}`, which the scene does not have",
            e.id, e.catalog
        )));
    }
    let mut used = vec![false; contents.len()];
    let mut matched = vec![None; item.relations.len()];
    for (o, oracle) in item.relations.iter().enumerate() {
        if let Some(r) =
            (0..contents.len()).find(|&r| !used[r] && differences(oracle, &contents[r]).is_empty())
        {
            used[r] = true;
            matched[o] = Some(r);
        }
    }
    for (o, oracle) in item.relations.iter().enumerate() {
        if matched[o].is_some() {
            continue;
        }
        // Name the closest unmatched relation's differences, so the breakdown says what went wrong.
        let closest = (0..contents.len())
            .filter(|&r| !used[r])
            .map(|r| (differences(oracle, &contents[r]), r))
            .min_by_key(|(d, _)| d.len());
        findings.push(semantic(match closest {
            Some((d, r)) if d.len() < 3 => {
                used[r] = true;
                format!(
                    "{}: wrong {} (relation `{}`)",
                    describe(oracle),
                    d.join(", "),
                    topology.relations[r].id
                )
            }
            _ => format!("{}: missing", describe(oracle)),
        }));
    }
    for (r, u) in used.iter().enumerate() {
        if !u {
            findings.push(semantic(format!(
                "unrequested relation `{}` ({})",
                topology.relations[r].id,
                topology.relations[r].kind.name()
            )));
        }
    }
    let oracle_of: BTreeMap<&str, usize> = matched
        .iter()
        .enumerate()
        .filter_map(|(o, r)| r.map(|r| (topology.relations[r].id.as_str(), o)))
        .collect();
    let given: Vec<BTreeSet<usize>> = topology
        .phases
        .iter()
        .map(|p| {
            p.active
                .iter()
                .filter_map(|id| oracle_of.get(id.as_str()).copied())
                .collect::<BTreeSet<_>>()
        })
        .filter(|s| !s.is_empty())
        .collect();
    let expected: Vec<BTreeSet<usize>> = item
        .phases
        .iter()
        .map(|p| p.iter().copied().collect())
        .collect();
    if findings.is_empty() && given != expected {
        findings.push(semantic(format!(
            "activation order: phases activate oracle relations {given:?}, expected {expected:?}"
        )));
    }
    let known: BTreeSet<&str> = topology.relations.iter().map(|r| r.id.as_str()).collect();
    for p in &topology.phases {
        for id in p.active.iter().filter(|id| !known.contains(id.as_str())) {
            findings.push(semantic(format!(
                "phase `{}` activates unknown relation `{id}`",
                p.name
            )));
        }
    }
    Shared { findings, matched }
}

/// A value's JSON, for messages.
fn w<T: Serialize + ?Sized>(value: &T) -> String {
    serde_json::to_string(value).unwrap_or_default()
}

/// Pairs that cannot both hold: a quantity constrained and the freedom that moves it kept.
const CONTRADICTIONS: [(Constrained, Freedom); 6] = [
    (Constrained::PathProgress, Freedom::MotionAlongPath),
    (Constrained::PointPosition, Freedom::TranslationAll),
    (Constrained::LineDistance, Freedom::TranslationAll),
    (Constrained::SignedPlaneOffset, Freedom::TranslationAll),
    (Constrained::Orientation, Freedom::RotationAll),
    (Constrained::DirectionAngle, Freedom::RotationAll),
];

fn geometric(
    profile: &Profile,
    spec: Option<&GeometricSpec>,
    scope: &BTreeSet<String>,
) -> Vec<Finding> {
    let spec_error = |detail: String| Finding {
        class: ErrorClass::GeometricSpecification,
        detail,
    };
    let prohibited = |detail: String| Finding {
        class: ErrorClass::ProhibitedCommitment,
        detail,
    };
    let Some(spec) = spec else {
        return vec![spec_error("no geometric specification".into())];
    };
    let mut out = Vec::new();
    if spec.observed != profile.observed {
        out.push(spec_error(format!(
            "observed {} instead of {}",
            w(&spec.observed),
            w(&profile.observed)
        )));
    }
    let banned: BTreeSet<_> = spec
        .constrained
        .intersection(&profile.prohibited_constrained)
        .collect();
    if !banned.is_empty() {
        out.push(prohibited(format!("constrains {}", w(&banned))));
    }
    let allowed: BTreeSet<Constrained> = spec
        .constrained
        .difference(&profile.prohibited_constrained)
        .copied()
        .collect();
    if allowed != profile.constrained {
        out.push(spec_error(format!(
            "constrained {} instead of {}",
            w(&spec.constrained),
            w(&profile.constrained)
        )));
    }
    let banned: BTreeSet<_> = spec
        .preserved
        .intersection(&profile.prohibited_preserved)
        .collect();
    if !banned.is_empty() {
        out.push(prohibited(format!("declares {} preserved", w(&banned))));
    }
    let kept: BTreeSet<Freedom> = spec
        .preserved
        .difference(&profile.prohibited_preserved)
        .copied()
        .collect();
    if kept != profile.preserved {
        out.push(spec_error(format!(
            "preserved {} instead of {}",
            w(&spec.preserved),
            w(&profile.preserved)
        )));
    }
    for (c, f) in CONTRADICTIONS {
        // A pair one of whose members is prohibited is already reported as that commitment.
        let reported = profile.prohibited_constrained.contains(&c)
            || profile.prohibited_preserved.contains(&f);
        if !reported && spec.constrained.contains(&c) && spec.preserved.contains(&f) {
            out.push(spec_error(format!(
                "contradictory: constrains {} and preserves {}",
                w(&c),
                w(&f)
            )));
        }
    }
    if spec.condition != profile.condition {
        out.push(spec_error(format!(
            "condition {:?} instead of {:?}",
            spec.condition, profile.condition
        )));
    }
    if &spec.scope != scope {
        out.push(spec_error(format!(
            "scope {:?} but the phases activate it in {:?}",
            spec.scope, scope
        )));
    }
    out
}

/// Every scheduled call's score, from a log.
pub fn score_log(suite: &Suite, records: &[CallRecord], limit_s: f64) -> Vec<ItemScore> {
    let mut last: BTreeMap<&str, &CallRecord> = BTreeMap::new();
    for r in records {
        last.insert(r.key.as_str(), r);
    }
    let mut scores = Vec::new();
    for condition in Condition::BOTH {
        for item in &suite.items {
            let key = super::key(item, condition);
            scores.push(score_item(
                suite,
                item,
                condition,
                last.get(key.as_str()).copied(),
                limit_s,
            ));
        }
    }
    scores
}
