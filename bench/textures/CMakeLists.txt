# benchmarks for textures/
