//! Commands that inspect without running: `validate`, `schema`, `world`, `prompt`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};
use serde_json::json;

use super::{Format, UsageError, load_scene, print_json, usage};

/// `taskmap validate` arguments.
#[derive(Args, Debug)]
pub struct ValidateArgs {
    /// Topology JSON file.
    file: PathBuf,
    /// Scene name or catalog path.
    #[arg(long)]
    scene: String,
    #[command(flatten)]
    robot: super::RobotArg,
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
}

/// Which JSON Schema `taskmap schema` prints.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq)]
pub enum SchemaKind {
    /// A Semantic Topology.
    Topology,
    /// A scene catalog.
    Catalog,
    /// A robot description.
    Robot,
}

/// `taskmap schema`.
pub(super) fn schema(which: SchemaKind) -> Result<ExitCode, UsageError> {
    out!(
        "{}",
        match which {
            SchemaKind::Topology => semantics::topology::schema(),
            SchemaKind::Catalog => semantics::catalog::schema(),
            SchemaKind::Robot => robots::schema(),
        }
    );
    Ok(ExitCode::SUCCESS)
}

/// `taskmap world`.
pub(super) fn world(scene: &str, robot: &str, format: Format) -> Result<ExitCode, UsageError> {
    let catalog = load_scene(scene, robot)?;
    if format == Format::Json {
        print_json(&semantics::world::describe(&catalog));
    } else {
        out_raw!("{}", semantics::world::describe_text(&catalog));
    }
    Ok(ExitCode::SUCCESS)
}

/// `taskmap prompt`.
pub(super) fn prompt(
    scene: &str,
    robot: &str,
    condition: planner::prompt::Condition,
) -> Result<ExitCode, UsageError> {
    out_raw!(
        "{}",
        planner::prompt::system(condition, &load_scene(scene, robot)?)
    );
    Ok(ExitCode::SUCCESS)
}

pub(super) fn validate(a: ValidateArgs) -> Result<ExitCode, UsageError> {
    let ValidateArgs {
        file,
        scene,
        robot,
        format,
    } = a;
    let catalog = load_scene(&scene, &robot.name)?;
    let bytes =
        std::fs::read(&file).or_else(|e| usage(format!("cannot read {}: {e}", file.display())))?;
    let Ok(text) = String::from_utf8(bytes) else {
        return usage(format!("{} is not UTF-8 text", file.display()));
    };
    let validation = semantics::validate::validate_str(&text, &catalog)
        .or_else(|e| usage(format!("{}: {e}", file.display())))?;
    if format == Format::Json {
        print_json(&json!({"valid": validation.is_valid(), "diagnostics": validation.diagnostics}));
    } else {
        for d in &validation.diagnostics {
            out!("{d}");
        }
        if validation.is_valid() {
            let typed = validation.typed.as_ref().expect("valid");
            out!(
                "valid: {} relations in {} phases against scene `{}`",
                typed.relations.len(),
                typed.phases.len(),
                catalog.scene
            );
            for r in &typed.relations {
                let what = match &r.action {
                    semantics::validate::TypedAction::Continuous { registration, .. } => {
                        format!(
                            "{} [{}]",
                            registration.form.info().name,
                            registration.sense.name()
                        )
                    }
                    semantics::validate::TypedAction::AvoidCollision => "collision leaves".into(),
                    semantics::validate::TypedAction::Gripper(c) => format!("gripper {c:?}"),
                };
                out!("  {:<12} {:<28} → {what}", r.id, r.relation.name());
            }
        }
    }
    Ok(if validation.is_valid() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
