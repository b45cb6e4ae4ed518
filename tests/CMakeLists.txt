# One test target per source file, from an explicit list (no globbing).  Labels: `fast` runs in
# `./porelab test`; `validate` only in `./porelab validate`.
include(GoogleTest)

function(porelab_test name source)
  cmake_parse_arguments(T "" "LABEL" "LIBS" ${ARGN})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  if(NOT T_LABEL)
    set(T_LABEL fast)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${T_LABEL} DISCOVERY_TIMEOUT 60)
endfunction()

porelab_test(test_hertz_impact porescale/test_hertz_impact.cpp LIBS porelab::porescale)
porelab_test(test_cvode_smoke reservoir/test_cvode_smoke.cpp LIBS porelab::reservoir)
porelab_test(test_nlopt_smoke calibrate/test_nlopt_smoke.cpp LIBS porelab::calibrate)
porelab_test(test_table upscale/test_table.cpp LIBS porelab::upscale)
