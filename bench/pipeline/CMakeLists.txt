# benchmarks for pipeline/
