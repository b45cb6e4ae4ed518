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
  # ctest -j2 runs two tests at once on the 2-core CI machine: one OpenMP thread each unless a
  # test asks for more itself (test_threads), and passive waiting so oversubscribed threads do not spin.
  gtest_discover_tests(${name} PROPERTIES LABELS ${T_LABEL} ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive"
                       DISCOVERY_TIMEOUT 60)
endfunction()

porelab_test(test_hertz_impact porescale/test_hertz_impact.cpp LIBS porelab::porescale)
porelab_test(test_force_derivative porescale/test_force_derivative.cpp LIBS porelab::porescale)
porelab_test(test_energy_conservation porescale/test_energy_conservation.cpp LIBS porelab::porescale)
porelab_test(test_friction_incline porescale/test_friction_incline.cpp LIBS porelab::porescale)
porelab_test(test_oblique_impact porescale/test_oblique_impact.cpp LIBS porelab::porescale)
porelab_test(test_threads porescale/test_threads.cpp LIBS porelab::porescale)
porelab_test(test_servo porescale/test_servo.cpp LIBS porelab::porescale)
porelab_test(test_hdf5_smoke porescale/test_hdf5_smoke.cpp LIBS porelab::porescale)
porelab_test(test_checkpoint porescale/test_checkpoint.cpp LIBS porelab::porescale)
porelab_test(test_run_writer porescale/test_run_writer.cpp LIBS porelab::porescale)
porelab_test(test_packing porescale/test_packing.cpp LIBS porelab::porescale)
porelab_test(test_bond_law porescale/test_bond_law.cpp LIBS porelab::porescale)
porelab_test(test_bond_dynamics porescale/test_bond_dynamics.cpp LIBS porelab::porescale)
porelab_test(test_units porescale/test_units.cpp LIBS porelab::porescale)
porelab_test(test_scene_errors porescale/test_scene_errors.cpp LIBS porelab::porescale)
porelab_test(test_cli porescale/test_cli.cpp LIBS porelab::porescale nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE PORESCALE_EXE="$<TARGET_FILE:porescale_app>")
add_dependencies(test_cli porescale_app)
porelab_test(test_validate_convergence porescale/test_validate_convergence.cpp LIBS porelab::porescale LABEL validate)
porelab_test(test_cvode_smoke reservoir/test_cvode_smoke.cpp LIBS porelab::reservoir)
porelab_test(test_nlopt_smoke calibrate/test_nlopt_smoke.cpp LIBS porelab::calibrate)
porelab_test(test_table upscale/test_table.cpp LIBS porelab::upscale)
