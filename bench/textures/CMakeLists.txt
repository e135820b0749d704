# benchmarks for textures/
cgpipe_add_bench(bench_textures bench_textures.cpp)
target_link_libraries(bench_textures PRIVATE cgpipe_textures)
