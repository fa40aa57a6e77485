//! Speed and sample-efficiency benchmarks of bottlegym. The criterion benches live in `benches/`,
//! the throughput programs in `src/bin/`.

/// `criterion_group!` with plots off, for the benches in `benches/`: criterion's plotters backend
/// panics after the first figure where it finds none of the fonts it looks for, and the results
/// are printed anyway.
#[macro_export]
macro_rules! bench_group {
    ($name:ident, $target:path) => {
        criterion::criterion_group! {
            name = $name;
            config = criterion::Criterion::default().without_plots();
            targets = $target
        }
    };
}

/// Removes `FLAG VALUE` from `args` and returns the value (`None` without the flag); `what`
/// names the value in the error for a flag without one.
pub fn take_flag(args: &mut Vec<String>, flag: &str, what: &str) -> Result<Option<String>, String> {
    let Some(i) = args.iter().position(|a| a == flag) else {
        return Ok(None);
    };
    if i + 1 >= args.len() {
        return Err(format!("{flag} needs {what}"));
    }
    let value = args.remove(i + 1);
    args.remove(i);
    if args.iter().any(|a| a == flag) {
        return Err(format!("{flag} given twice"));
    }
    Ok(Some(value))
}

/// Whether the switch `flag` (a flag without a value) is on the command line; takes every
/// occurrence out of `args`.
pub fn take_switch(args: &mut Vec<String>, flag: &str) -> bool {
    let found = args.iter().any(|a| a == flag);
    args.retain(|a| a != flag);
    found
}

/// Removes `--config FILE` from `args` and returns the file's text, for the programs that run
/// the environments with a TOML override of their defaults.
pub fn take_config_arg(args: &mut Vec<String>) -> Result<Option<String>, String> {
    let Some(path) = take_flag(args, "--config", "a TOML file")? else {
        return Ok(None);
    };
    std::fs::read_to_string(&path)
        .map(Some)
        .map_err(|e| format!("--config {path}: {e}"))
}

/// The exit status of a program whose work is `run`: success, or its error on stderr and failure.
pub fn exit_code(run: impl FnOnce() -> Result<(), String>) -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("Error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// Removes `FLAG NUMBER` from `args` and parses it, `default` without the flag.
pub fn take_number<T: std::str::FromStr>(args: &mut Vec<String>, flag: &str, default: T) -> Result<T, String> {
    take_flag(args, flag, "a number")?.map_or(Ok(default), |v| {
        v.parse().map_err(|_| format!("{flag}: not a number: {v}"))
    })
}

/// Removes `--scale full|quick|smoke` from `args` (`full` without it).
pub fn take_scale(args: &mut Vec<String>) -> Result<bottlegym_agents::scale::Scale, String> {
    match take_flag(args, "--scale", "full, quick or smoke")? {
        None => Ok(bottlegym_agents::scale::Scale::Full),
        Some(name) => {
            bottlegym_agents::grid::scale_of(&name).ok_or(format!("--scale: expected full, quick or smoke, got {name}"))
        }
    }
}

/// Removes `--preset v0|paper|robot` from `args` (`v0` without it, so that a study row names
/// every switch it turns on).
pub fn take_preset(args: &mut Vec<String>) -> Result<bottlegym_env::preset::Preset, String> {
    take_flag(args, "--preset", "v0, paper or robot")?
        .map_or(Ok(bottlegym_env::preset::Preset::V0), |p| p.parse())
        .map_err(|e: bottlegym_env::EnvError| e.to_string())
}

/// The sweep of one study map: `reps` repetitions per set from `base_seed`, on every core, no
/// progress bar.
pub fn map_spec(reps: u32, base_seed: u64) -> bottlegym_agents::sweep::SweepSpec {
    bottlegym_agents::sweep::SweepSpec {
        repetitions: reps,
        base_seed,
        threads: 0,
        progress: false,
        stop_after: None,
        cancel: None,
    }
}

/// Ends a program's argument parsing: an argument left over is an error naming it.
pub fn no_more_args(args: &[String]) -> Result<(), String> {
    match args.first() {
        Some(extra) => Err(format!("unknown argument {extra}")),
        None => Ok(()),
    }
}

/// The value after `name` on the command line parsed as a `T`, or `default` without it; a value
/// that does not parse ends the program with a message naming the flag.
pub fn flag_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    let args: Vec<String> = std::env::args().collect();
    match args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)) {
        None => default,
        Some(v) => v.parse().unwrap_or_else(|_| {
            eprintln!("error: {name} {v:?} is not a valid value");
            std::process::exit(2)
        }),
    }
}
