# ctest spot_docs_citations: every design document a source cites is in the repository.
# Fails when a source, scenario, script or Markdown file outside results/ cites a design document under docs/
# that does not exist, or cites a design document by a name that is not a file here ("reference
# section N", "reference.md", "reference §N": the briefs those names came from are not shipped).
# Usage: cmake -DSOURCE_DIR=<repo> -P SpotDocsCitations.cmake
set(problems "")
set(cited 0)
file(GLOB_RECURSE files
     ${SOURCE_DIR}/planner/* ${SOURCE_DIR}/baselines/* ${SOURCE_DIR}/sim/* ${SOURCE_DIR}/scenarios/*
     ${SOURCE_DIR}/bench/* ${SOURCE_DIR}/world/* ${SOURCE_DIR}/scripts/* ${SOURCE_DIR}/cmake/*
     ${SOURCE_DIR}/docs/* ${SOURCE_DIR}/examples/* ${SOURCE_DIR}/README.md ${SOURCE_DIR}/CMakeLists.txt)
list(FILTER files INCLUDE REGEX "\\.(hpp|h|cpp|cc|py|yaml|md|txt|cmake|in)$|/scripts/[^/.]+$")
list(FILTER files EXCLUDE REGEX "/bench/fuzz/corpus/|/SpotDocsCitations\\.cmake$")
foreach(f ${files})
  file(RELATIVE_PATH rel ${SOURCE_DIR} ${f})
  file(STRINGS ${f} lines REGEX "docs/[A-Za-z0-9_-]+\\.md|[Rr]eference (section|§) ?[0-9]|reference\\.md")
  foreach(line IN LISTS lines)
    if(line MATCHES "[Rr]eference (section|§) ?[0-9]|(^|[^/A-Za-z_-])reference\\.md")
      list(APPEND problems "${rel}: cites a document that is not in the repository: ${line}")
    endif()
    string(REGEX MATCHALL "docs/[A-Za-z0-9_-]+\\.md" names "${line}")
    foreach(n IN LISTS names)
      math(EXPR cited "${cited} + 1")
      if(NOT EXISTS ${SOURCE_DIR}/${n})
        list(APPEND problems "${rel}: cites ${n}, which does not exist")
      endif()
    endforeach()
  endforeach()
endforeach()
if(cited EQUAL 0)
  message(FATAL_ERROR "docs citations: no citation of docs/*.md found under ${SOURCE_DIR}")
endif()
if(problems)
  list(JOIN problems "\n  " text)
  message(FATAL_ERROR "docs citations:\n  ${text}")
endif()
message(STATUS "docs citations: ${cited} citations of docs/*.md, every file present")
