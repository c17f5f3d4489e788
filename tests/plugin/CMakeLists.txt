# Plugin tests: the example plugin built against an installed SpotBench and run through spotsim
# (check_plugin.py), and tiny defective plugins (test_plugins.cpp) that spotsim must refuse or
# survive (check_bad_plugins.py).
find_package(Python3 COMPONENTS Interpreter REQUIRED)

set(_spot_test_plugins fault no_entry abi_mismatch clash bad_options)
set(_spot_i 1)
foreach(p ${_spot_test_plugins})
  add_library(spot_test_plugin_${p} MODULE test_plugins.cpp)
  target_compile_definitions(spot_test_plugin_${p} PRIVATE SPOT_TEST_PLUGIN=${_spot_i})
  target_link_libraries(spot_test_plugin_${p} PRIVATE spot::core)
  spot_warnings(spot_test_plugin_${p})
  set_target_properties(spot_test_plugin_${p} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/test_plugins)
  math(EXPR _spot_i "${_spot_i} + 1")
endforeach()

add_test(NAME spot_plugin_bad_plugins
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_bad_plugins.py $<TARGET_FILE:spotsim>
                 ${CMAKE_BINARY_DIR}/lib/test_plugins ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/bad_work)
set_tests_properties(spot_plugin_bad_plugins PROPERTIES TIMEOUT 120 LABELS plugin)

string(TOUPPER "${CMAKE_BUILD_TYPE}" _spot_bt)
add_test(NAME spot_plugin_example
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_plugin.py
                 --cmake ${CMAKE_COMMAND} --build-dir ${PROJECT_BINARY_DIR} --source-dir ${PROJECT_SOURCE_DIR}
                 --work-dir ${CMAKE_CURRENT_BINARY_DIR}/example_work --spotsim $<TARGET_FILE:spotsim>
                 --generator ${CMAKE_GENERATOR} --cxx ${CMAKE_CXX_COMPILER} --build-type ${CMAKE_BUILD_TYPE}
                 "--cxx-flags=${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_spot_bt}}")
set_tests_properties(spot_plugin_example PROPERTIES TIMEOUT 600 LABELS "install;plugin")
