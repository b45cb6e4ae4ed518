# upscale: sweeps of lab tests -> constitutive tables; table schema, interpolation, export.
add_library(upscale_lib SHARED table.cpp table_io.cpp closed_form_table.cpp)
set_target_properties(upscale_lib PROPERTIES OUTPUT_NAME upscale)
target_include_directories(upscale_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(upscale_lib PUBLIC porelab::common)
add_library(porelab::upscale ALIAS upscale_lib)

# The sweep runner (upscale run): porescale's scene/ and run/ entry points, so it is a library of
# its own and upscale_lib (linked by the reservoir) stays free of porescale.
# porelab_commit.h (PORELAB_COMMIT), brought up to date by every build
add_custom_target(porelab_commit COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/porelab_commit.h
                                         -P ${PROJECT_SOURCE_DIR}/cmake/write_commit.cmake
                  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/porelab_commit.h)
add_library(upscale_sweep_lib SHARED sweep/scene_run.cpp sweep/sweep_file.cpp sweep/sweep_tables.cpp sweep/sweep_runner.cpp sweep/mpi_ranks.cpp)
set_target_properties(upscale_sweep_lib PROPERTIES OUTPUT_NAME upscale_sweep)
target_include_directories(upscale_sweep_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(upscale_sweep_lib PUBLIC porelab::upscale porelab::porescale nlohmann_json::nlohmann_json fmt::fmt toml11::toml11)
target_include_directories(upscale_sweep_lib PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_dependencies(upscale_sweep_lib porelab_commit)
# mpirun -n R upscale run: OpenMPI where CMake finds it (sweep/mpi_ranks.h); without it one rank
if(MPI_C_FOUND)
  target_link_libraries(upscale_sweep_lib PRIVATE MPI::MPI_C)
  target_compile_definitions(upscale_sweep_lib PRIVATE PORELAB_HAVE_MPI OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)  # the C API only
endif()
add_library(porelab::upscale_sweep ALIAS upscale_sweep_lib)

add_executable(upscale_app app/main.cpp)
set_target_properties(upscale_app PROPERTIES OUTPUT_NAME upscale)
target_link_libraries(upscale_app PRIVATE upscale_sweep_lib CLI11::CLI11)
porelab_light_optimisation(upscale_sweep_lib)
porelab_light_optimisation(upscale_app)
