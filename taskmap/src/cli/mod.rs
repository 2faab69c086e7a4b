//! The `taskmap` command line: one module per command group; each parses its arguments,
//! calls library functions and prints.

use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

/// taskmap: language-level task specifications compiled to continuous control.
#[derive(Parser, Debug)]
#[command(name = "taskmap", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Inspect and evaluate the registered relation forms.
    Forms {
        #[command(subcommand)]
        command: forms::FormsCommand,
    },
    /// The paper's E2 experiments.
    E2 {
        #[command(subcommand)]
        command: e2::E2Command,
    },
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        command: bench::BenchCommand,
    },
    /// Executes a topology in MuJoCo: validate, ground, control every physics step (1 ms unless --timestep), write a report.
    Run(run::RunArgs),
    /// The paper's tables from executions.
    Table {
        #[command(subcommand)]
        command: table::TableCommand,
    },
    /// The robots a run can drive: `list`, or `show NAME`.
    Robots {
        #[command(subcommand)]
        command: robots_cmd::RobotsCommand,
    },
    /// Prints a JSON Schema: `topology`, `catalog` or `robot`.
    Schema {
        #[arg(value_enum)]
        which: inspect::SchemaKind,
    },
    /// Prints the semantic world description of a scene, with the robot's hand, for a
    /// language model.
    World {
        /// Scene name (`stacking`) or path to a catalog file.
        scene: String,
        #[command(flatten)]
        robot: RobotArg,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// Instruction → topology by a language model → validation (→ MuJoCo with --run).
    Plan(language::PlanArgs),
    /// The paper's E3: N0 and N1 nut-insertion topologies in one scene, compared by relation
    /// sets, phase boundaries and release times.
    E3(e3::E3Args),
    /// The paper's closed-loop ablations.
    Ablate {
        #[command(subcommand)]
        command: ablation::AblateCommand,
    },
    /// Prints the system prompt a model gets for a scene under condition R or G.
    Prompt {
        /// Scene name or catalog path.
        #[arg(long)]
        scene: String,
        /// R (relation level) or G (geometry explicit).
        #[arg(long, default_value = "R", value_parser = language::condition)]
        condition: planner::prompt::Condition,
        #[command(flatten)]
        robot: RobotArg,
    },
    /// The paper's E1: relation-interface responsibility (conditions R and G).
    E1 {
        #[command(subcommand)]
        command: language::E1Command,
    },
    /// Serves the MCP tools over stdio (describe_world, list_relations, get_topology_schema,
    /// validate_topology, execute_topology).
    Mcp(crate::mcp::McpArgs),
    /// Validates a topology against a scene: exit 0 valid, 1 with diagnostics, 2 unreadable.
    Validate(inspect::ValidateArgs),
    /// Success under faults: families × faults × magnitudes × seeds, with recovery, Wilson
    /// 95 % intervals, terminal errors and regressions.
    Stress(stress::StressArgs),
    /// Combines the shards of a sweep (their `--lines` files, or E1 logs) into the table and
    /// plot of the whole sweep, with its exit code.
    Merge(merge::MergeArgs),
}

/// `--timestep`, for every command that runs the simulation.
#[derive(clap::Args, Debug)]
pub(crate) struct TimestepArg {
    /// Physics step and control period in seconds, from 0.0001 to 0.002 (longer is faster
    /// and less faithful; see `sim::session::Timestep`).
    // A negative step is a mistake to explain, not an unknown flag `-0`.
    #[arg(
        long = "timestep",
        default_value_t,
        value_name = "SECONDS",
        allow_negative_numbers = true
    )]
    pub step: sim::session::Timestep,
}

/// `--robot`, for every command that runs the simulation.
#[derive(clap::Args, Debug)]
pub(crate) struct RobotArg {
    /// The robot: a shipped robot's name (`taskmap robots list`) or a description file's path.
    #[arg(long = "robot", default_value = robots::DEFAULT, value_name = "NAME", value_parser = robot_name)]
    pub name: String,
}

/// A `--robot` value whose description reads and checks.
fn robot_name(s: &str) -> Result<String, String> {
    robots::Registry::shipped()
        .find(s)
        .map(|_| s.to_string())
        .map_err(|e| e.to_string())
}

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq)]
pub(crate) enum Format {
    Table,
    Json,
}

/// Writes a line to stdout; a closed pipe (`taskmap … | head`) ends the process quietly
/// instead of panicking.
macro_rules! out {
    () => { out!("") };
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = writeln!(std::io::stdout(), $($t)*) {
            if e.kind() == std::io::ErrorKind::BrokenPipe { std::process::exit(0) }
        }
    }};
}

/// Like [`out!`] without the newline.
macro_rules! out_raw {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = write!(std::io::stdout(), $($t)*) {
            if e.kind() == std::io::ErrorKind::BrokenPipe { std::process::exit(0) }
        }
    }};
}

mod ablation;
mod bench;
mod check;
mod e2;
mod e3;
mod forms;
mod inspect;
mod language;
mod merge;
mod robots_cmd;
mod run;
mod shard;
mod stress;
mod sweep;
mod table;

/// A refusal of user input: one line on stderr, exit code 2.
pub struct UsageError(pub String);

pub(crate) fn usage<T>(msg: impl Into<String>) -> Result<T, UsageError> {
    Err(UsageError(msg.into()))
}

/// Whether the command line parses, without running anything (the deploy/ scripts' test).
pub fn accepts<I, T>(args: I) -> Result<(), String>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    Cli::try_parse_from(args)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// Parses arguments and runs the command.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match dispatch(cli.command) {
        Ok(code) => code,
        Err(UsageError(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
    }
}

pub(crate) fn print_json(v: &impl serde::Serialize) {
    out!("{}", serde_json::to_string_pretty(v).expect("serialisable"));
}

/// Resolves a scene name to its catalog (`sim/scenes/NAME.catalog.json`) or reads a path, with
/// `robot`'s hand in it.
pub fn load_scene(scene: &str, robot: &str) -> Result<semantics::catalog::Catalog, UsageError> {
    let robot = sim::robot::description(robot).or_else(|e| usage(e.to_string()))?;
    let path = if scene.ends_with(".json") || scene.contains('/') {
        std::path::PathBuf::from(scene)
    } else {
        sim::scenes_dir().join(format!("{scene}.catalog.json"))
    };
    if !path.exists() && !scene.contains('/') && !scene.ends_with(".json") {
        let known = sim::scene_names();
        return usage(format!("no scene `{scene}` (scenes: {})", known.join(", ")));
    }
    semantics::catalog::Catalog::load(&path, &robot)
        .or_else(|e| usage(e.to_string().replace('\n', " ")))
}

/// The MuJoCo bodies of a scene (`sim/scenes/NAME.xml`).
pub fn scene_xml(catalog: &semantics::catalog::Catalog) -> Result<String, UsageError> {
    sim::scene_xml(&catalog.scene).or_else(usage)
}

/// Where a sweep's plot goes: `--plot FILE`, else `NAME.png` in its `--out` folder, else
/// nowhere.
pub(crate) fn plot_path(
    plot: Option<std::path::PathBuf>,
    out: Option<&std::path::Path>,
    name: &str,
) -> Option<std::path::PathBuf> {
    plot.or_else(|| out.map(|dir| dir.join(format!("{name}.png"))))
}

/// Draws a plot into `path` (creating its folder), saying where on stderr so JSON on stdout
/// stays clean.
pub(crate) fn write_plot(
    path: Option<std::path::PathBuf>,
    draw: impl FnOnce(&std::path::Path) -> Result<(), String>,
) -> Result<(), UsageError> {
    let Some(path) = path else {
        return Ok(());
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .or_else(|e| usage(format!("cannot create {}: {e}", dir.display())))?;
    }
    draw(&path).or_else(|e| usage(format!("cannot draw {}: {e}", path.display())))?;
    eprintln!("plot: {}", path.display());
    Ok(())
}

/// The repository's root, where the examples are.
pub(crate) fn repository() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn dispatch(command: Command) -> Result<ExitCode, UsageError> {
    match command {
        Command::Forms { command } => forms::forms(command),
        Command::E2 { command } => e2::command(command),
        Command::Bench { command } => bench::command(command),
        Command::Run(args) => run::command(args),
        Command::Table { command } => table::command(command),
        Command::Schema { which } => inspect::schema(which),
        Command::Robots { command } => robots_cmd::robots(command),
        Command::World {
            scene,
            robot,
            format,
        } => inspect::world(&scene, &robot.name, format),
        Command::Plan(args) => language::plan_command(args),
        Command::E3(args) => e3::e3_command(args),
        Command::Ablate { command } => ablation::lock_command(command),
        Command::Prompt {
            scene,
            condition,
            robot,
        } => inspect::prompt(&scene, &robot.name, condition),
        Command::E1 { command } => language::e1_command(command),
        Command::Mcp(args) => crate::mcp::serve(args).or_else(usage),
        Command::Validate(args) => inspect::validate(args),
        Command::Stress(args) => stress::command(args),
        Command::Merge(args) => merge::command(args),
    }
}
