# One test target per source file, from an explicit list (no globbing).  Labels: `fast` runs in
# `./porelab test`; `validate` only in `./porelab validate`.
# With PORELAB_FUZZ only the libFuzzer targets are built here (tests/fuzz).
if(PORELAB_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()
include(GoogleTest)

function(porelab_test name source)
  cmake_parse_arguments(T "" "LABEL" "LIBS" ${ARGN})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common)
  porelab_light_optimisation(${name})
  if(NOT T_LABEL)
    set(T_LABEL fast)
  endif()
  # ctest -j2 runs two tests at once on the 2-core CI machine: one OpenMP thread each unless a
  # test asks for more itself (test_threads), and passive waiting so oversubscribed threads do not spin.
  if(T_LABEL STREQUAL "validate")
    # built only by ./porelab validate (cmake --build --target porelab_validate), so its tests are
    # listed from the source at configure time rather than discovered from the built program
    set_target_properties(${name} PROPERTIES EXCLUDE_FROM_ALL ON)
    add_dependencies(porelab_validate ${name})
    gtest_add_tests(TARGET ${name} SOURCES ${source} TEST_LIST listed)
    set_tests_properties(${listed} PROPERTIES LABELS ${T_LABEL} ENVIRONMENT "OMP_NUM_THREADS=1"
                         ENVIRONMENT_MODIFICATION "OMP_WAIT_POLICY=set:passive")
  else()
    gtest_discover_tests(${name} PROPERTIES LABELS ${T_LABEL} ENVIRONMENT "OMP_NUM_THREADS=1"
                         ENVIRONMENT_MODIFICATION "OMP_WAIT_POLICY=set:passive"
                         DISCOVERY_TIMEOUT 60)
  endif()
endfunction()
# The programs of the long validation (label validate): ./porelab validate builds this target.
add_custom_target(porelab_validate)

porelab_test(test_hertz_impact porescale/test_hertz_impact.cpp LIBS porelab::porescale)
porelab_test(test_force_derivative porescale/test_force_derivative.cpp LIBS porelab::porescale)
porelab_test(test_energy_conservation porescale/test_energy_conservation.cpp LIBS porelab::porescale)
porelab_test(test_friction_incline porescale/test_friction_incline.cpp LIBS porelab::porescale)
porelab_test(test_rolling_resistance porescale/test_rolling_resistance.cpp LIBS porelab::porescale)
porelab_test(test_oblique_impact porescale/test_oblique_impact.cpp LIBS porelab::porescale)
porelab_test(test_contact_friction porescale/test_contact_friction.cpp LIBS porelab::porescale)
target_compile_definitions(test_contact_friction PRIVATE PORELAB_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
porelab_test(test_threads porescale/test_threads.cpp LIBS porelab::porescale)
porelab_test(test_servo porescale/test_servo.cpp LIBS porelab::porescale)
porelab_test(test_hdf5_smoke porescale/test_hdf5_smoke.cpp LIBS porelab::porescale)
porelab_test(test_checkpoint porescale/test_checkpoint.cpp LIBS porelab::porescale)
porelab_test(test_run_writer porescale/test_run_writer.cpp LIBS porelab::porescale)
porelab_test(test_packing porescale/test_packing.cpp LIBS porelab::porescale)
porelab_test(test_bond_law porescale/test_bond_law.cpp LIBS porelab::porescale)
porelab_test(test_bond_dynamics porescale/test_bond_dynamics.cpp LIBS porelab::porescale)
porelab_test(test_bond_scene porescale/test_bond_scene.cpp LIBS porelab::porescale nlohmann_json::nlohmann_json)
porelab_test(test_bond_agglomerate porescale/test_bond_agglomerate.cpp LIBS porelab::porescale)
porelab_test(test_units porescale/test_units.cpp LIBS porelab::porescale)
porelab_test(test_scene_errors porescale/test_scene_errors.cpp LIBS porelab::porescale)
porelab_test(test_scene_groups porescale/test_scene_groups.cpp LIBS porelab::porescale nlohmann_json::nlohmann_json)
porelab_test(test_lab_analysis porescale/test_lab_analysis.cpp LIBS porelab::porescale)
porelab_test(test_lab_servo porescale/test_lab_servo.cpp LIBS porelab::porescale)
porelab_test(test_lab_triaxial porescale/test_lab_triaxial.cpp LIBS porelab::porescale)
porelab_test(test_lab_lattice porescale/test_lab_lattice.cpp LIBS porelab::porescale)
porelab_test(test_lab_oedometer porescale/test_lab_oedometer.cpp LIBS porelab::porescale nlohmann_json::nlohmann_json)
porelab_test(test_lab_compaction porescale/test_lab_compaction.cpp LIBS porelab::porescale nlohmann_json::nlohmann_json)
porelab_test(test_cli porescale/test_cli.cpp LIBS porelab::porescale nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE PORESCALE_EXE="$<TARGET_FILE:porescale_app>")
add_dependencies(test_cli porescale_app)
porelab_test(test_bad_input porescale/test_bad_input.cpp LIBS toml11::toml11)
target_compile_definitions(test_bad_input PRIVATE PORESCALE_EXE="$<TARGET_FILE:porescale_app>" RESERVOIR_EXE="$<TARGET_FILE:reservoir_app>"
                           UPSCALE_EXE="$<TARGET_FILE:upscale_app>" CALIBRATE_EXE="$<TARGET_FILE:calibrate_app>"
                           PORELAB_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(test_bad_input porescale_app reservoir_app upscale_app calibrate_app)
porelab_test(test_faults porescale/test_faults.cpp LIBS porelab::common nlohmann_json::nlohmann_json)
target_compile_definitions(test_faults PRIVATE PORESCALE_EXE="$<TARGET_FILE:porescale_app>" RESERVOIR_EXE="$<TARGET_FILE:reservoir_app>"
                           UPSCALE_EXE="$<TARGET_FILE:upscale_app>" PORELAB_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(test_faults porescale_app reservoir_app upscale_app)
porelab_test(test_validate_convergence porescale/test_validate_convergence.cpp LIBS porelab::porescale LABEL validate)
porelab_test(test_cvode_smoke reservoir/test_cvode_smoke.cpp LIBS porelab::reservoir)
porelab_test(test_nlopt_smoke calibrate/test_nlopt_smoke.cpp LIBS porelab::calibrate)
porelab_test(test_calibration calibrate/test_calibration.cpp LIBS porelab::calibrate porelab::upscale_sweep nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(test_calibration PRIVATE PORELAB_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data" PORELAB_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                           CALIBRATE_EXE="$<TARGET_FILE:calibrate_app>")
add_dependencies(test_calibration calibrate_app)
porelab_test(test_table upscale/test_table.cpp LIBS porelab::upscale)
porelab_test(test_depletion_analytic reservoir/test_depletion_analytic.cpp LIBS porelab::reservoir)
porelab_test(test_mass_balance reservoir/test_mass_balance.cpp LIBS porelab::reservoir)
porelab_test(test_jacobian reservoir/test_jacobian.cpp LIBS porelab::reservoir)
porelab_test(test_rock_table reservoir/test_rock_table.cpp LIBS porelab::reservoir)
porelab_test(test_stress_transfer reservoir/test_stress_transfer.cpp LIBS porelab::reservoir)
porelab_test(test_field reservoir/test_field.cpp LIBS porelab::reservoir)
target_compile_definitions(test_field PRIVATE PORELAB_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
target_compile_definitions(test_scene_groups PRIVATE PORELAB_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
porelab_test(validate_lab_seed porescale/validate_lab_seed.cpp LIBS porelab::porescale nlohmann_json::nlohmann_json LABEL validate)
target_compile_definitions(validate_lab_seed PRIVATE PORELAB_DATA_DIR="${PROJECT_SOURCE_DIR}/data" PORELAB_BUILD_DIR="${PROJECT_BINARY_DIR}")
# not a test: prints the seed-reproduction tables from what validate_lab_seed wrote (./porelab validate runs it)
add_executable(validate_lab_report porescale/validate_lab_report.cpp)
set_target_properties(validate_lab_report PROPERTIES EXCLUDE_FROM_ALL ON)
add_dependencies(porelab_validate validate_lab_report)
porelab_light_optimisation(validate_lab_report)
target_link_libraries(validate_lab_report PRIVATE porelab::porescale nlohmann_json::nlohmann_json)
target_compile_definitions(validate_lab_report PRIVATE PORELAB_DATA_DIR="${PROJECT_SOURCE_DIR}/data" PORELAB_BUILD_DIR="${PROJECT_BINARY_DIR}")
# The fuzz targets' inputs replayed as tests (tests/fuzz/CMakeLists.txt).
add_subdirectory(fuzz)

# Include layering (tools/check_layers.sh): every include between folders points down; the
# checker itself must refuse the upward edges planted in data/layers_upward.
add_test(NAME Layers.IncludesPointDown COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check_layers.sh)
add_test(NAME Layers.CheckerRefusesUpwardIncludes COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check_layers.sh
                                                          ${CMAKE_CURRENT_SOURCE_DIR}/data/layers_upward)
set_tests_properties(Layers.IncludesPointDown Layers.CheckerRefusesUpwardIncludes PROPERTIES LABELS fast)

# The key references (docs/scene-keys.md, docs/field-keys.md) are what the readers record while
# reading data/ now (tools/key_reference.sh); the check must refuse a stale page.
add_test(NAME Docs.KeyReferenceUpToDate COMMAND bash ${PROJECT_SOURCE_DIR}/tools/key_reference.sh ${PROJECT_BINARY_DIR} --check)
add_test(NAME Docs.KeyReferenceCheckRefusesAStalePage COMMAND bash ${PROJECT_SOURCE_DIR}/tools/key_reference.sh ${PROJECT_BINARY_DIR}
                                                               --check ${CMAKE_CURRENT_SOURCE_DIR}/data/keys_stale)
set_tests_properties(Docs.KeyReferenceUpToDate Docs.KeyReferenceCheckRefusesAStalePage PROPERTIES LABELS fast)
set_tests_properties(Docs.KeyReferenceCheckRefusesAStalePage PROPERTIES
                     PASS_REGULAR_EXPRESSION "scene-keys.md differs from what the readers accept now.*\n.*field-keys.md differs")
set_tests_properties(Layers.CheckerRefusesUpwardIncludes PROPERTIES
                     PASS_REGULAR_EXPRESSION "core/upward.h -> engine/simulation.h.*\nupward include: reservoir/reach.cpp -> core/particles.h"
                     FAIL_REGULAR_EXPRESSION "every edge points down")

# Figures: `porelab plot` (tools/plot) on the outputs of small lab, oedometer, dissolution and
# reservoir runs, read back from the SVG text; run.xdmf of a bonded run with breaks checked against
# run.h5 and opened in ParaView's readers where pvpython is installed.  Debian's python3 with
# python3-matplotlib and python3-h5py (./porelab installs them).
find_program(PORELAB_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(PORELAB_PYTHON3 python3)
find_program(PORELAB_PVPYTHON pvpython)
set(plot_work ${PROJECT_BINARY_DIR}/plot_tests)
set(plot_test ${PORELAB_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/plot/test_plot.py --bin $<TARGET_FILE_DIR:porescale_app> --work ${plot_work})
add_test(NAME Plot.Runs COMMAND ${plot_test} --case runs)
set_tests_properties(Plot.Runs PROPERTIES FIXTURES_SETUP plot_runs LABELS fast ENVIRONMENT "OMP_NUM_THREADS=1")
foreach(c triaxial oedometer dissolution forecast stress_transfer table accuracy bench calibration unknown)
  add_test(NAME Plot.${c} COMMAND ${plot_test} --case ${c})
  set_tests_properties(Plot.${c} PROPERTIES FIXTURES_REQUIRED plot_runs LABELS fast)
endforeach()
add_test(NAME Xdmf.BondedRunOpensInParaView COMMAND ${PORELAB_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/plot/check_xdmf.py ${plot_work}/triaxial
                                                    --expect particles,bonds,walls,cracks --pvpython ${PORELAB_PVPYTHON})
set_tests_properties(Xdmf.BondedRunOpensInParaView PROPERTIES FIXTURES_REQUIRED plot_runs LABELS fast)
porelab_test(test_sweep_tables upscale/test_sweep_tables.cpp LIBS porelab::upscale_sweep)
porelab_test(test_sweep upscale/test_sweep.cpp LIBS porelab::upscale_sweep)
target_compile_definitions(test_sweep PRIVATE UPSCALE_EXE="$<TARGET_FILE:upscale_app>" RESERVOIR_EXE="$<TARGET_FILE:reservoir_app>"
                           PORELAB_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(test_sweep upscale_app reservoir_app)
if(MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(test_sweep PRIVATE PORELAB_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()

# OPM Flow on the twin deck of data/fields/opm_linear_1d.toml (validate; skipped without `flow`,
# which ./porelab validate installs): cumulative production within 2%
add_test(NAME Validate.OpmFlowRocktab
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/data/opm/compare_with_flow.py --reservoir $<TARGET_FILE:reservoir_app>
                 --upscale $<TARGET_FILE:upscale_app> --field ${PROJECT_SOURCE_DIR}/data/fields/opm_linear_1d.toml
                 --deck ${PROJECT_SOURCE_DIR}/data/opm/LINEAR_1D.DATA --work ${PROJECT_BINARY_DIR}/validate_opm_rocktab)
set_tests_properties(Validate.OpmFlowRocktab PROPERTIES LABELS validate SKIP_RETURN_CODE 77)
# the same twin on BHP control: the Peaceman well index against Flow's, rates within 3% of Flow at
# <= 0.25-day steps (its own time-step error printed)
add_test(NAME Validate.OpmFlowPeacemanBhp
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/data/opm/compare_with_flow.py --reservoir $<TARGET_FILE:reservoir_app>
                 --upscale $<TARGET_FILE:upscale_app> --field ${PROJECT_SOURCE_DIR}/data/fields/opm_linear_1d.toml
                 --deck ${PROJECT_SOURCE_DIR}/data/opm/LINEAR_1D.DATA --work ${PROJECT_BINARY_DIR}/validate_opm_peaceman_bhp --bhp 30 --fine)
set_tests_properties(Validate.OpmFlowPeacemanBhp PROPERTIES LABELS validate SKIP_RETURN_CODE 77 TIMEOUT 1200)
# water injection on the twin deck of data/fields/opm_linear_1d_injection.toml (closed-form rock,
# OPM's ROCK): cumulative injection within 2% of Flow at <= 0.25-day steps (its own time-step
# error printed)
add_test(NAME Validate.OpmFlowWaterInjection
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/data/opm/compare_with_flow.py --reservoir $<TARGET_FILE:reservoir_app>
                 --upscale $<TARGET_FILE:upscale_app> --field ${PROJECT_SOURCE_DIR}/data/fields/opm_linear_1d_injection.toml
                 --deck ${PROJECT_SOURCE_DIR}/data/opm/LINEAR_1D_INJECTION.DATA --work ${PROJECT_BINARY_DIR}/validate_opm_water_injection --fine)
set_tests_properties(Validate.OpmFlowWaterInjection PROPERTIES LABELS validate SKIP_RETURN_CODE 77 TIMEOUT 1200)
