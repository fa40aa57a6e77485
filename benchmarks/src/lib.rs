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
