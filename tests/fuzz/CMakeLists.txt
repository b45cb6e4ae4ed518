# Fuzz targets, one per reader (README.md in this folder).  With PORELAB_FUZZ (clang) each links
# libFuzzer's main(); otherwise each links replay_main.cpp and one test per target replays its
# seed corpus and its crash regressions (label fast: `./porelab test` runs them).

function(porelab_fuzz_target name source)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  if(PORELAB_FUZZ)
    add_executable(${name} ${source})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    add_executable(${name} ${source} replay_main.cpp)
    add_test(NAME ${name}_replay
             COMMAND ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    set_tests_properties(${name}_replay PROPERTIES LABELS "fast;fuzz" TIMEOUT 60
                         ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
  endif()
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  porelab_light_optimisation(${name})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_compile_definitions(${name} PRIVATE PORELAB_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
endfunction()

porelab_fuzz_target(fuzz_scene fuzz_scene.cpp LIBS porelab::porescale)
porelab_fuzz_target(fuzz_field fuzz_field.cpp LIBS porelab::reservoir)
porelab_fuzz_target(fuzz_particle_file fuzz_particle_file.cpp LIBS porelab::porescale)
porelab_fuzz_target(fuzz_table_csv fuzz_table_csv.cpp LIBS porelab::upscale)
porelab_fuzz_target(fuzz_table_h5 fuzz_table_h5.cpp LIBS porelab::upscale)
porelab_fuzz_target(fuzz_rocktab fuzz_rocktab.cpp LIBS porelab::upscale)

# Every fuzz target, for tools/fuzz.sh: cmake --build DIR --target porelab_fuzz_targets
add_custom_target(porelab_fuzz_targets DEPENDS fuzz_scene fuzz_field fuzz_particle_file fuzz_table_csv fuzz_table_h5 fuzz_rocktab)
