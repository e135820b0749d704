# benchmarks for programs/
