// Benchmarks of the noise family (issue 4); filled in by its own change.

#include <benchmark/benchmark.h>
