# porescale: the pore-scale DEM engine (library) and the `porescale` command.
# Shared library so that the static registrars of contact laws (and later bonds, lab tests) always
# run: a static archive would let the linker drop the translation units nobody names.
# Contact laws and their sub-models register themselves: every contact/*.cpp is built, so a new
# sub-model (e.g. a rolling resistance) is one new file there.
file(GLOB PORESCALE_CONTACT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/contact/*.cpp)
add_library(porescale_lib SHARED
  ${PORESCALE_CONTACT_SOURCES}
  core/particles.cpp
  core/neighbor.cpp
  core/groups.cpp
  wall/wall.cpp
  wall/servo.cpp
  bond/bond_model.cpp
  bond/dissolution.cpp
  bond/fragments.cpp
  bond/bond_io.cpp
  engine/simulation.cpp
  engine/schedule.cpp
  pack/packing.cpp
  pack/particle_file.cpp
  pack/agglomerate.cpp
  io/output.cpp
  io/checkpoint.cpp
  io/bond_report.cpp
  lab/analysis.cpp
  lab/lab_test.cpp
  lab/cell.cpp
  lab/isotropic_compaction.cpp
  lab/triaxial.cpp
  lab/lattice_elastic.cpp
  lab/uniaxial_strain.cpp
  lab/stressed_dissolution.cpp
  scene/scene.cpp
  scene/scene_particles.cpp
  scene/scene_groups.cpp
  scene/scene_bonds.cpp
  run/runner.cpp
  verify/experiments.cpp
)
set_target_properties(porescale_lib PROPERTIES OUTPUT_NAME porescale)
target_include_directories(porescale_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(porescale_lib PUBLIC porelab::common Eigen3::Eigen OpenMP::OpenMP_CXX fmt::fmt HDF5::HDF5 toml11::toml11
                      nlohmann_json::nlohmann_json)
add_library(porelab::porescale ALIAS porescale_lib)

add_executable(porescale_app app/main.cpp app/bench.cpp app/accuracy.cpp app/demo_scene.cpp)
set_target_properties(porescale_app PROPERTIES OUTPUT_NAME porescale)
target_compile_definitions(porescale_app PRIVATE PORELAB_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
target_link_libraries(porescale_app PRIVATE porescale_lib CLI11::CLI11 nlohmann_json::nlohmann_json)
porelab_light_optimisation(porescale_app)
