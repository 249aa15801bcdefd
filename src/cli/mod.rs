//! Command-line parsing (clap) and dispatch.

/// `writeln!` into a `String` (cannot fail).
macro_rules! outln {
    ($o:expr) => {{
        $o.push('\n');
    }};
    ($o:expr, $($t:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($o, $($t)*);
    }};
}

mod bench;
mod db;
mod hand;
mod object;
mod plan;
mod plot;
mod quality;

use clap::{Parser, Subcommand};

/// Multi-objective particle-swarm grasp planning.
#[derive(Parser, Debug)]
#[command(name = "graspswarm", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Hand models: DOF, joints, limits, couplings, fingertip positions.
    #[command(subcommand)]
    Hand(hand::HandCommand),
    /// Objects: shape, size, mass, centre of mass, torque scale, mesh checks.
    #[command(subcommand)]
    Object(object::ObjectCommand),
    /// Run a swarm algorithm on benchmark problems and report HV, IGD and wall time.
    Bench(bench::BenchArgs),
    /// Evaluate grasp quality metrics on contacts from a JSON file.
    Quality(quality::QualityArgs),
    /// Plan grasps with a particle swarm and print the archive (the Pareto front).
    Plan(plan::PlanArgs),
    /// Figures: front, convergence, grasp, snapshots, metrics (PNG or SVG).
    #[command(subcommand)]
    Plot(plot::PlotCommand),
    /// Grasp databases: runs, grasps, show, export, merge, stats.
    #[command(subcommand)]
    Db(db::DbCommand),
}

/// Parse the command line and run it.
pub fn run() -> anyhow::Result<()> {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                e.exit();
            }
            anyhow::bail!("{}", usage_error_line(&e.render().to_string()));
        }
    };
    match cli.command {
        Command::Hand(c) => hand::run(c),
        Command::Object(c) => object::run(c),
        Command::Bench(a) => bench::run(a),
        Command::Quality(a) => quality::run(a),
        Command::Plan(a) => plan::run(a),
        Command::Db(c) => db::run(c),
        Command::Plot(c) => plot::run(c),
    }
}

/// A clap usage error on one line: its message and the values it suggests, without the usage
/// block and the pointer to `--help` (the one line that `main` prints after `error: `).
fn usage_error_line(rendered: &str) -> String {
    let lines = rendered.lines().map(str::trim).filter(|l| {
        !l.is_empty() && !l.starts_with("Usage:") && !l.starts_with("For more information")
    });
    let text = lines.collect::<Vec<_>>().join(" ");
    text.strip_prefix("error: ").unwrap_or(&text).to_string()
}

/// Write a command's output to stdout; a closed pipe (`| head`) is not an error.
pub(crate) fn emit(out: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(out.as_bytes())
        .and_then(|_| stdout.flush())
    {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => Ok(r?),
    }
}

/// An error and its causes on one line.
pub fn one_line(e: &anyhow::Error) -> String {
    let mut s = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !s.contains(&c) {
            s.push_str(": ");
            s.push_str(&c);
        }
    }
    s.replace('\n', " ")
}

/// Parse a comma-separated list of numbers.
pub(crate) fn parse_list(s: &str, what: &str) -> anyhow::Result<Vec<f64>> {
    s.split(',')
        .map(|t| {
            let v: f64 = t
                .trim()
                .parse()
                .map_err(|_| anyhow::anyhow!("{what}: '{}' is not a number", t.trim()))?;
            if !v.is_finite() {
                anyhow::bail!("{what}: '{}' is not finite", t.trim());
            }
            Ok(v)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_usage_error_is_one_line() {
        let rendered = "error: invalid value 'nsga2' for '--algorithm <ALGORITHM>'\n  [possible values: pso, smpso]\n\nFor more information, try '--help'.\n";
        assert_eq!(
            super::usage_error_line(rendered),
            "invalid value 'nsga2' for '--algorithm <ALGORITHM>' [possible values: pso, smpso]"
        );
    }
}
