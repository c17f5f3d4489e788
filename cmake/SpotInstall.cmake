# Install rules of the planner as a library: headers, static libraries and the CMake package
# SpotBench (SpotBenchConfig.cmake + version file) with the targets spot::<name> for spot_<name>.
# A consumer: find_package(SpotBench REQUIRED) and target_link_libraries(app PRIVATE spot::spot).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(SPOT_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/SpotBench)

# spot_install_libraries(spot_core spot_collision ...): each target (made by spot_add_library in
# its module directory) with its module's include/ tree, exported as spot::<name without spot_>.
function(spot_install_libraries)
  foreach(t ${ARGN})
    get_target_property(dir ${t} SOURCE_DIR)
    string(REGEX REPLACE "^spot_" "" export_name ${t})
    set_target_properties(${t} PROPERTIES EXPORT_NAME ${export_name})
    install(DIRECTORY ${dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
            FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
  endforeach()
  install(TARGETS ${ARGN} EXPORT SpotBenchTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT SpotBenchTargets NAMESPACE spot:: FILE SpotBenchTargets.cmake
          DESTINATION ${SPOT_INSTALL_CMAKEDIR})
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/SpotBenchConfig.cmake.in
                                ${PROJECT_BINARY_DIR}/SpotBenchConfig.cmake
                                INSTALL_DESTINATION ${SPOT_INSTALL_CMAKEDIR})
  # 0.x: a minor version may change the API.
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/SpotBenchConfigVersion.cmake
                                   VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/SpotBenchConfig.cmake
                ${PROJECT_BINARY_DIR}/SpotBenchConfigVersion.cmake
          DESTINATION ${SPOT_INSTALL_CMAKEDIR})
endfunction()
