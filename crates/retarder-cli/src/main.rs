//! `retarder`: simulate a heavy vehicle braking with a hydrodynamic retarder.
//!
//! A thin front end: arguments are parsed here, scenarios are loaded and checked by
//! `retarder-io`, simulated by `retarder-core`, drawn by `retarder-plot`.

#![forbid(unsafe_code)]

#[macro_use]
mod stdout;
mod check;
mod fmu;
mod linearize;
mod progress;
mod simulate;
mod static_cmd;
mod study;
mod sweep;
mod table;
mod valve_curve;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Exit code for bad input: scenario, route or signal files, arguments, or an output folder
/// that may not be written (nothing was run, nothing written).
pub const EXIT_INPUT: u8 = 2;
/// Exit code for a run that failed (solver error) or results that could not be written.
pub const EXIT_RUN: u8 = 1;
/// Exit code after SIGINT (Ctrl-C) or SIGTERM: the partial results were removed.
pub const EXIT_INTERRUPTED: u8 = 130;

/// Refuses an output folder that may not receive results (exit code 2), before any run.
pub fn check_out(dir: &std::path::Path, inputs: &[PathBuf]) -> Result<(), u8> {
    retarder_io::output::check_writable(dir, inputs).map_err(out_error)
}

/// Prints an output-folder error; its exit code: 2 for a folder that may not or cannot be
/// written, 1 for a failure on the way.
pub fn out_error(e: retarder_io::output::OutputError) -> u8 {
    eprintln!("error: {e}");
    if e.is_refusal() {
        EXIT_INPUT
    } else {
        EXIT_RUN
    }
}

/// Prints a tool command's report and where it wrote, or its error with exit code `code`.
pub fn report(result: anyhow::Result<(String, std::path::PathBuf)>, code: u8) -> Result<(), u8> {
    match result {
        Ok((text, dir)) => {
            out!("{text}");
            outln!("wrote {}", dir.display());
            Ok(())
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            Err(code)
        }
    }
}

#[derive(Parser)]
#[command(name = "retarder", version, about = "Heavy vehicle with a hydrodynamic retarder on downhill routes", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario: writes timeseries.csv, summary.json, scenario.json and plots.
    Simulate {
        /// Scenario file (TOML).
        file: PathBuf,
        /// Output folder (default: out/<scenario name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a scenario key: --set vehicle.mass_kg=18000 (TOML value syntax).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Do not write plots.
        #[arg(long)]
        no_plot: bool,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
        /// Timing: run the simulation N times in this process (the first N−1 for their time
        /// only); summary.json's wall_time_s is then the fastest run's.
        #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100000))]
        repeat: u32,
        /// The time series' file formats, comma-separated: csv (timeseries.csv), arrow
        /// (timeseries.arrow, an Arrow IPC/Feather file of float64 columns).
        #[arg(long, value_name = "FORMATS", value_delimiter = ',', default_value = "csv")]
        format: Vec<simulate::Format>,
    },
    /// Validate a scenario without running it and print the resolved parameters.
    Check {
        /// Scenario file (TOML).
        file: PathBuf,
        /// Override a scenario key (as for simulate).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
    },
    /// The valve's static curve (pressure over current, rising and falling) and the port area
    /// over spool position, for circular and rectangular ports.
    ValveCurve {
        /// Scenario whose valve to use (default: the paper's valve).
        file: Option<PathBuf>,
        /// Output folder (default: out/valve-curve).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a scenario key (as for simulate).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
    },
    /// The brake's static characteristics (Fig 4.1–4.4), the current-for-torque map and the
    /// 1 s response check.
    Static {
        /// Scenario whose brake to use (default: the paper's 0.32 m brake).
        file: Option<PathBuf>,
        /// Output folder (default: out/static).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a scenario key (as for simulate).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
    },
    /// The retarding chart: the steepest descent held at each speed, short term and sustained
    /// (coolant), with and without engine drag, per gear.
    Capability {
        /// Scenario whose vehicle and brake to use (default: the paper's bus).
        file: Option<PathBuf>,
        /// Highest speed of the chart [km/h].
        #[arg(long, default_value_t = 100.0)]
        max_speed_km_h: f64,
        /// Output folder (default: out/capability-<name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a scenario key (as for simulate).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
    },
    /// Weight-specific speeds of a descent (GSRS): for each mass the highest safe constant speed,
    /// the brakes' temperature at the bottom and the posted speed (docs/wss.md).
    Wss {
        /// Scenario whose vehicle (and route) to use (default: the paper's bus).
        file: Option<PathBuf>,
        /// The descent's grade [%] (its magnitude: a downgrade), with --length-km; default: the
        /// scenario's route.
        #[arg(long, allow_hyphen_values = true)]
        grade_percent: Option<f64>,
        /// The descent's length [km], with --grade-percent.
        #[arg(long)]
        length_km: Option<f64>,
        /// The masses [kg], comma-separated (default: 50, 62.5, 75, 87.5 and 100 % of
        /// vehicle.mass_kg).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        masses_kg: Vec<f64>,
        /// "vehicle": the scenario's vehicle and endurance brakes with the GSRS brake law;
        /// "gsrs": GSRS's published procedure (its drag and engine brake).
        #[arg(long, default_value = "vehicle", value_parser = ["vehicle", "gsrs"])]
        method: String,
        /// The road's speed limit [km/h]: the highest speed the table gives.
        #[arg(long, default_value_t = 130.0)]
        speed_limit_km_h: f64,
        /// Output folder (default: out/wss-<name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a scenario key (as for simulate).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
    },
    /// Linear models: at an operating point (two of speed, filling, grade; the third is the
    /// steady state) with Bode data, margins, steps and PID tuning, or the paper's eight.
    Linearize {
        /// Scenario (vehicle level; default: the paper's bus).
        file: Option<PathBuf>,
        /// The paper's eight models (two brakes × p_N ∈ {0.25, 0.5, 0.75, 1}).
        #[arg(long)]
        paper_set: bool,
        /// Operating point: speed_km_h=…, filling=…, grade_percent=… (two of them).
        #[arg(long = "at", value_name = "KEY=VALUE")]
        at: Vec<String>,
        /// Override a scenario key (as for simulate).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Closed-loop time constant of the SIMC tuning [s].
        #[arg(long, default_value_t = 3.0)]
        tau_c: f64,
        /// Tolerance of the validity intervals [-].
        #[arg(long, default_value_t = 0.05)]
        tolerance: f64,
        /// Output folder [default: out/linearize-<scenario name>, or out/linearize-paper-set
        /// with --paper-set].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Pack a scenario (model.level = full, brake or valve) as an FMI 2.0 Co-Simulation FMU:
    /// inputs, outputs and parameters from the scenario (docs/fmu.md).
    Fmu {
        /// Scenario file.
        file: PathBuf,
        /// The FMU file (default: <scenario name>.fmu).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a scenario key (as for simulate).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Print nothing on success.
        #[arg(long)]
        quiet: bool,
    },
    /// Print the JSON Schema of an output file: summary-vehicle, summary-valve (valve and
    /// brake levels), summary-full (the whole chain).
    Schema {
        /// Which schema.
        name: String,
    },
    /// Run a scenario over the product (or zip) of varied keys, on all cores, into one table
    /// (sweep.csv: a row per run with the varied keys and the run's summary figures).
    Sweep {
        /// Scenario file (TOML or JSON).
        file: PathBuf,
        /// A varied key: key=start:stop:count (evenly spaced, both ends included) or
        /// key=v1,v2,… (repeat for more keys).
        #[arg(long = "vary", value_name = "KEY=RANGE|LIST", required = true)]
        vary: Vec<String>,
        /// Take the k-th value of every key together instead of every combination.
        #[arg(long)]
        zip: bool,
        /// Override a scenario key in every run (as for simulate).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Output folder [default: out/sweep-<scenario stem>, or out/sweep-<stem>-K-of-N].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Threads [default: all cores]; the table does not depend on it.
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Run only the K-th of N interleaved slices (a job array's task; `retarder merge`
        /// joins the slices).
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// A summary figure to plot over the varied keys (repeat; default: the level's usual ones).
        #[arg(long, value_name = "FIGURE")]
        plot: Vec<String>,
        /// Keep each run's time series too (runs/run-NNNNNN.csv; by default only the table).
        #[arg(long)]
        keep_series: bool,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Fit scenario parameters to a measured time series (least squares): values, standard
    /// errors, correlations, and a warning for what the data cannot determine.
    Identify {
        /// Scenario file (TOML or JSON): the model and the starting values.
        file: PathBuf,
        /// The measurement: CSV with time_s and columns named as the model's outputs.
        #[arg(long)]
        data: PathBuf,
        /// The keys to fit, comma-separated.
        #[arg(long, value_name = "KEY,KEY,…")]
        fit: String,
        /// The measured columns to fit [default: every column of the data but time_s].
        #[arg(long, value_name = "COLUMN,COLUMN,…")]
        columns: Option<String>,
        /// Narrower bounds for a fitted key (repeat): KEY=LO:HI.
        #[arg(long, value_name = "KEY=LO:HI")]
        bounds: Vec<String>,
        /// Override a scenario key (as for simulate).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Output folder [default: out/identify-<scenario stem>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Find the best values of bounded parameters for a goal on the run's summary figures,
    /// under constraints (derivative-free Nelder–Mead; whole-number parameters rounded).
    Design {
        /// Scenario file (TOML or JSON): the run each design is judged by.
        file: PathBuf,
        /// A companion scenario judged with it (repeat): the parameters are set in it too,
        /// and its figures are read as STEM.figure (its file's stem).
        #[arg(long, value_name = "FILE")]
        also: Vec<PathBuf>,
        /// Make this summary figure as small as possible.
        #[arg(long, value_name = "FIGURE")]
        minimize: Option<String>,
        /// Make it as large as possible.
        #[arg(long, value_name = "FIGURE")]
        maximize: Option<String>,
        /// Bring it as close as possible to a value: FIGURE=VALUE.
        #[arg(long, value_name = "FIGURE=VALUE")]
        target: Option<String>,
        /// A parameter and its bounds (repeat): KEY=LO:HI.
        #[arg(long, value_name = "KEY=LO:HI", required = true)]
        over: Vec<String>,
        /// A constraint (repeat): FIGURE<=VALUE or FIGURE>=VALUE.
        #[arg(long = "subject-to", value_name = "FIGURE<=VALUE")]
        subject_to: Vec<String>,
        /// Most runs to spend.
        #[arg(long, default_value_t = 200)]
        budget: usize,
        /// Override a scenario key (as for simulate).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Output folder [default: out/design-<scenario stem>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Join the folders of one sweep's shards into one sweep folder.
    Merge {
        /// The shard folders (every shard 1…N once).
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Run the project's named studies (the paper's figures).
    Study {
        /// Study name (see --list).
        name: Option<String>,
        /// List the studies.
        #[arg(long)]
        list: bool,
        /// Run every study.
        #[arg(long)]
        all: bool,
        /// Output folder (default: out/studies/<name>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// `retarder capability`.
fn capability(file: Option<&std::path::Path>, max_km_h: f64, out: Option<PathBuf>, sets: &[String]) -> Result<(), u8> {
    if !(max_km_h.is_finite() && (10.0..=300.0).contains(&max_km_h)) {
        eprintln!("error: --max-speed-km-h must be in [10, 300], got {max_km_h}");
        return Err(EXIT_INPUT);
    }
    let (base, inputs) = valve_curve::base_scenario(file, sets)?;
    let dir = out.unwrap_or_else(|| PathBuf::from("out").join(format!("capability-{}", base.name)));
    check_out(&dir, &inputs)?;
    report(retarder_studies::capability::capability(&base, max_km_h, &dir).map(|o| (o.report, o.dir)), EXIT_RUN)
}

/// What `retarder wss` is asked.
struct WssArgs {
    grade_percent: Option<f64>,
    length_km: Option<f64>,
    masses_kg: Vec<f64>,
    method: String,
    speed_limit_km_h: f64,
}

/// `retarder wss`.
fn wss(file: Option<&std::path::Path>, a: WssArgs, out: Option<PathBuf>, sets: &[String]) -> Result<(), u8> {
    use retarder_core::wss::Method;
    if !(a.speed_limit_km_h.is_finite() && a.speed_limit_km_h > 5.0 && a.speed_limit_km_h <= 300.0) {
        eprintln!("error: --speed-limit-km-h: expected a speed in (5, 300] km/h, got {}", a.speed_limit_km_h);
        return Err(EXIT_INPUT);
    }
    let (base, inputs) = valve_curve::base_scenario(file, sets)?;
    let masses = if a.masses_kg.is_empty() { retarder_studies::wss::default_masses(&base) } else { a.masses_kg };
    // Each mass through the scenario's own checks: a mass out of vehicle.mass_kg's range is
    // refused with the key, and the defaults derived from the mass follow it.
    let mut scenarios = Vec::with_capacity(masses.len());
    for m in &masses {
        let mut with = sets.to_vec();
        with.push(format!("vehicle.mass_kg={m}"));
        let sc = match file {
            Some(f) => crate::simulate::load(f, &with),
            None => crate::simulate::load_defaults(&with),
        }
        .inspect_err(|_| eprintln!("error: --masses-kg: the mass {m} kg is refused as vehicle.mass_kg (above)"))?;
        scenarios.push(sc.scenario);
    }
    let stretches = match retarder_studies::wss::stretches(&base, a.grade_percent, a.length_km) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e:#}");
            return Err(EXIT_INPUT);
        }
    };
    let method = if a.method == "gsrs" { Method::Gsrs } else { Method::Vehicle };
    let dir = out.unwrap_or_else(|| PathBuf::from("out").join(format!("wss-{}", base.name)));
    check_out(&dir, &inputs)?;
    report(
        retarder_studies::wss::wss(&base.name, &scenarios, &stretches, method, a.speed_limit_km_h, &dir)
            .map(|o| (o.report, o.dir)),
        EXIT_RUN,
    )
}

/// `retarder schema NAME`.
fn schema(name: &str) -> Result<(), u8> {
    let level = name.strip_prefix("summary-").unwrap_or("");
    match retarder_core::sim::report::summary_schema(level) {
        Some(s) => {
            outln!("{}", serde_json::to_string_pretty(&s).unwrap_or_default());
            Ok(())
        }
        None => {
            eprintln!("error: no schema named '{name}'; there are summary-vehicle, summary-valve and summary-full");
            Err(EXIT_INPUT)
        }
    }
}

fn main() -> ExitCode {
    // Ctrl-C and SIGTERM: remove this run's partial result folders; the previous results stay.
    let _ = ctrlc::set_handler(|| {
        retarder_io::output::remove_partials();
        eprintln!("interrupted: partial results removed; earlier results are untouched");
        std::process::exit(i32::from(EXIT_INTERRUPTED));
    });
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate { file, out, sets, no_plot, quiet, repeat, format } => {
            simulate::run(&file, out, &sets, !no_plot, quiet, repeat, &format)
        }
        Command::Check { file, sets } => check::run(&file, &sets),
        Command::Sweep { file, vary, zip, sets, out, threads, shard, plot, keep_series, quiet } => {
            sweep::run(&sweep::Args {
                file: &file,
                vary: &vary,
                zip,
                sets: &sets,
                out,
                threads,
                shard: shard.as_deref(),
                plot: &plot,
                keep_series,
                quiet,
            })
        }
        Command::Merge { shards, out, quiet } => sweep::merge(&shards, &out, quiet),
        Command::Design { file, also, minimize, maximize, target, over, subject_to, budget, sets, out, quiet } => {
            sweep::design(&sweep::DesignArgs {
                file: &file,
                also: &also,
                minimize: minimize.as_deref(),
                maximize: maximize.as_deref(),
                target: target.as_deref(),
                over: &over,
                subject_to: &subject_to,
                budget,
                sets: &sets,
                out,
                quiet,
            })
        }
        Command::Identify { file, data, fit, columns, bounds, sets, out, quiet } => {
            sweep::identify(&sweep::IdentifyArgs {
                file: &file,
                data: &data,
                fit: &fit,
                columns: columns.as_deref(),
                bounds: &bounds,
                sets: &sets,
                out,
                quiet,
            })
        }
        Command::Study { name, list, all, out } => study::run(name.as_deref(), list, all, out),
        Command::Schema { name } => schema(&name),
        Command::Fmu { file, out, sets, quiet } => fmu::run(&file, out, &sets, quiet),
        Command::Wss { file, grade_percent, length_km, masses_kg, method, speed_limit_km_h, out, sets } => {
            wss(file.as_deref(), WssArgs { grade_percent, length_km, masses_kg, method, speed_limit_km_h }, out, &sets)
        }
        Command::Capability { file, max_speed_km_h, out, sets } => {
            capability(file.as_deref(), max_speed_km_h, out, &sets)
        }
        Command::ValveCurve { file, out, sets } => valve_curve::run(file.as_deref(), out, &sets),
        Command::Static { file, out, sets } => static_cmd::run(file.as_deref(), out, &sets),
        Command::Linearize { file, paper_set, at, sets, tau_c, tolerance, out } => {
            linearize::run(file.as_deref(), paper_set, &at, &sets, tau_c, tolerance, out)
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(code) => ExitCode::from(code),
    }
}
