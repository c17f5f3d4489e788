# bench/: the closed loop, the campaign runner and CLI, trace I/O, Google Benchmark suites.
spot_optional_subdirectory(loop)       # spot::loop: closed-loop trial, method registry, trace writer
spot_optional_subdirectory(trace)      # spot::trace: JSON and trace-file reading (renderer, analysis)
spot_optional_subdirectory(campaign)   # spot::campaign: runner, CSV, merge, tables
spot_optional_subdirectory(report)     # spot::report: `spotsim report` (HTML page, failure gallery, clips)
spot_optional_subdirectory(cluster)    # spot::cluster: spotsim submit/status (Slurm arrays, local, GNU parallel)
spot_optional_subdirectory(cli)        # spotsim
spot_optional_subdirectory(fuzz)       # fuzzed entry points, libFuzzer drivers, corpus replay
if(SPOT_BUILD_BENCHMARKS)
  spot_optional_subdirectory(micro)    # spot_micro: every *_bench.cpp in bench/micro/
endif()
