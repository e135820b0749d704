# benchmarks for pipeline/
cgpipe_add_bench(cgpipe_pipeline_bench bench_pipeline.cpp)
target_link_libraries(cgpipe_pipeline_bench PRIVATE cgpipe_pipeline)
