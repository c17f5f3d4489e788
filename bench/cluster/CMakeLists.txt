# spot::cluster: `spotsim submit` / `spotsim status` (Slurm job arrays, local processes, GNU
# parallel job lists) on top of the campaign runner's shards and merge.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

spot_add_library(spot_cluster ALIAS spot::cluster
  SOURCES
    src/resources.cpp
    src/process.cpp
    src/job_scripts.cpp
    src/submit.cpp
    src/cluster_command.cpp
  DEPS spot::campaign
  PRIVATE_DEPS CLI11::CLI11 nlohmann_json::nlohmann_json)

if(SPOT_BUILD_TESTS)
  include(tests/tests.cmake)
endif()
