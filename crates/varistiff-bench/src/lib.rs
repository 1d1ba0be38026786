//! Nothing here: the benchmarks are in `benches/` (`cargo bench -p varistiff-bench`,
//! docs/performance.md).
