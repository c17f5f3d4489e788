# bench/: the closed loop, the campaign runner and CLI, trace I/O, Google Benchmark suites.

# spot::bench: what the loop and the campaign share (include/spot/bench: TrialConfig, TrialRecord,
# RunTrial's declaration; locale-independent number text).
add_library(spot_bench INTERFACE)
target_include_directories(spot_bench INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(spot_bench INTERFACE spot::core spot::world spot::scenario)
add_library(spot::bench ALIAS spot_bench)

add_subdirectory(process)    # spot::process: planners as programs speaking the process protocol
add_subdirectory(loop)       # spot::loop: closed-loop trial, method registry, trace writer
add_subdirectory(trace)      # spot::trace: JSON and trace-file reading (renderer, analysis)
add_subdirectory(campaign)   # spot::campaign: runner, CSV, merge, tables
add_subdirectory(compare)    # spot::compare: `spotsim compare` (paired tests of methods and campaigns)
add_subdirectory(results_db) # spot::results_db: `spotsim export --sqlite`
add_subdirectory(report)     # spot::report: `spotsim report` (HTML page, failure gallery, clips)
add_subdirectory(cluster)    # spot::cluster: spotsim submit/status (Slurm arrays, local, GNU parallel)
add_subdirectory(cli)        # spotsim
add_subdirectory(fuzz)       # fuzzed entry points, libFuzzer drivers, corpus replay
if(SPOT_BUILD_BENCHMARKS)
  add_subdirectory(micro)  # spot_micro: every *_bench.cpp in bench/micro/
endif()
