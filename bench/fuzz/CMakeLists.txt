# bench/fuzz: the fuzzed entry points (a library, in every build) and
#  - with SPOT_BUILD_FUZZERS=ON (Clang: the `fuzz` preset) one libFuzzer binary per target,
#    bin/fuzz/fuzz_<target>, run by .ci/run for 60 s each on its corpus (corpus/<target>/);
#  - with SPOT_BUILD_TESTS=ON the replay of every committed corpus file (regression test).
find_package(nlohmann_json 3 REQUIRED)
spot_add_library(spot_fuzz_entries ALIAS spot::fuzz_entries
  SOURCES fuzz_entries.cpp
  DEPS spot::cli spot::cli_registry spot::campaign spot::process spot::scenario spot::trace
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
target_include_directories(spot_fuzz_entries PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

if(SPOT_BUILD_FUZZERS)
  foreach(target scenario trace trials_csv spotsim_args sweep yaml_aliases process_reply)
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    target_link_libraries(fuzz_${target} PRIVATE spot::fuzz_entries)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin/fuzz)
  endforeach()
endif()

spot_add_test(spot_fuzz_corpus_tests
  SOURCES corpus_test.cpp
  DEPS spot::fuzz_entries)
if(SPOT_BUILD_TESTS)
  target_compile_definitions(spot_fuzz_corpus_tests PRIVATE SPOT_FUZZ_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/corpus")
endif()
