//! Speed and sample-efficiency benchmarks of bottlegym. The criterion benches live in `benches/`,
//! the throughput programs in `src/bin/`.

/// `criterion_group!` with plots off, for the benches in `benches/`: criterion's plotters backend
/// panics after the first figure where it finds none of the fonts it looks for, and the figures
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
