# benchmarks for programs/: ms/frame per built-in scene, size, normalize method and thread count
cgpipe_add_bench(bench_scenes bench_scenes.cpp)
target_link_libraries(bench_scenes PRIVATE cgpipe_programs)
