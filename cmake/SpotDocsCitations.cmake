# ctest spot_docs_citations: every Markdown document a source names is in the repository.
# Scans sources, scenarios, scripts, CMake files and Markdown outside results/ for names ending in
# `.md` and fails when one is no file of the repository (a design document must live in docs/ and
# be cited there), or when a path under docs/ does not exist. Tests may name files they write
# (outputs in temporary folders), so only the docs/ rule holds in tests/ folders.
# Usage: cmake -DSOURCE_DIR=<repo> -P SpotDocsCitations.cmake
cmake_policy(SET CMP0057 NEW)  # if(... IN_LIST ...) in script mode
set(problems "")
set(cited 0)
# Every Markdown file name the repository holds (results/ included: generated tables are named).
file(GLOB_RECURSE present RELATIVE ${SOURCE_DIR} ${SOURCE_DIR}/*.md)
list(FILTER present EXCLUDE REGEX "^(build|\\.git)[^/]*/")
set(present_names "")
foreach(p IN LISTS present)
  get_filename_component(n ${p} NAME)
  list(APPEND present_names ${n})
endforeach()
file(GLOB_RECURSE files
     ${SOURCE_DIR}/planner/* ${SOURCE_DIR}/baselines/* ${SOURCE_DIR}/sim/* ${SOURCE_DIR}/scenarios/*
     ${SOURCE_DIR}/bench/* ${SOURCE_DIR}/world/* ${SOURCE_DIR}/scripts/* ${SOURCE_DIR}/cmake/*
     ${SOURCE_DIR}/docs/* ${SOURCE_DIR}/examples/* ${SOURCE_DIR}/tests/* ${SOURCE_DIR}/README.md
     ${SOURCE_DIR}/CMakeLists.txt)
list(FILTER files INCLUDE REGEX "\\.(hpp|h|cpp|cc|py|yaml|md|txt|cmake|in)$|/scripts/[^/.]+$")
list(FILTER files EXCLUDE REGEX "/bench/fuzz/corpus/")
foreach(f ${files})
  file(RELATIVE_PATH rel ${SOURCE_DIR} ${f})
  file(STRINGS ${f} lines REGEX "[A-Za-z0-9_-]+\\.md")
  foreach(line IN LISTS lines)
    string(REGEX MATCHALL "[A-Za-z0-9_/.-]*[A-Za-z0-9_-]+\\.md" names "${line}")
    foreach(n IN LISTS names)
      math(EXPR cited "${cited} + 1")
      get_filename_component(base ${n} NAME)
      if(n MATCHES "^docs/" AND NOT EXISTS ${SOURCE_DIR}/${n})
        list(APPEND problems "${rel}: cites ${n}, which does not exist")
      elseif(NOT base IN_LIST present_names AND NOT rel MATCHES "(^|/)tests/")
        list(APPEND problems "${rel}: names ${base}, which is no file of this repository")
      endif()
    endforeach()
  endforeach()
endforeach()
if(cited EQUAL 0)
  message(FATAL_ERROR "docs citations: no Markdown document named under ${SOURCE_DIR}")
endif()
if(problems)
  list(REMOVE_DUPLICATES problems)
  list(JOIN problems "\n  " text)
  message(FATAL_ERROR "docs citations:\n  ${text}")
endif()
message(STATUS "docs citations: ${cited} names of Markdown documents, every one a file here")
