# spot::results_db: `spotsim export --sqlite` (result folders into one SQLite database, libsqlite3).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)

spot_add_library(spot_results_db ALIAS spot::results_db
  SOURCES src/sqlite.cpp src/export.cpp src/export_command.cpp
  DEPS spot::campaign
  PRIVATE_DEPS CLI11::CLI11 nlohmann_json::nlohmann_json SQLite::SQLite3)

if(SPOT_BUILD_TESTS)
  spot_add_test(spot_results_db_tests
    SOURCES tests/export_test.cpp
    DEPS spot::results_db spot::cluster SQLite::SQLite3 nlohmann_json::nlohmann_json)
  add_dependencies(spot_results_db_tests spotsim_pairs)
  target_compile_definitions(spot_results_db_tests PRIVATE
    SPOTSIM_PAIRS="$<TARGET_FILE:spotsim_pairs>"
    SPOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
