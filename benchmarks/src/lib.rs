//! Speed and sample-efficiency benchmarks of bottlegym. The criterion benches live in `benches/`,
//! the throughput programs in `src/bin/`.
