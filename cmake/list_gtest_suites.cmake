# Writes a CTest file with one test per GoogleTest suite of EXE (run as `EXE
# --gtest_filter=Suite.*`). One process per suite instead of one per test: every process
# start loads OpenImageIO's ~260 shared libraries, which costs about half a second here.
# Called after each build of the test binary: cmake -DEXE=... -DOUT=... -P this file.
execute_process(COMMAND "${EXE}" --gtest_list_tests OUTPUT_VARIABLE listing RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${EXE} --gtest_list_tests failed: ${rc}")
endif()
string(REPLACE "\n" ";" lines "${listing}")
set(content "")
foreach(line IN LISTS lines)
  if(line MATCHES "^([^ #][^ ]*)\\.")
    set(suite "${CMAKE_MATCH_1}")
    string(APPEND content "add_test([=[${suite}]=] \"${EXE}\" \"--gtest_filter=${suite}.*\")\n")
    string(APPEND content "set_tests_properties([=[${suite}]=] PROPERTIES TIMEOUT 900)\n")
  endif()
endforeach()
file(WRITE "${OUT}" "${content}")
