# porescale: the pore-scale DEM engine (library) and the `porescale` command.
# Shared library so that the static registrars of contact laws (and later bonds, lab tests) always
# run: a static archive would let the linker drop the translation units nobody names.
add_library(porescale_lib SHARED
  core/particles.cpp
  core/neighbor.cpp
  core/simulation.cpp
  core/units.cpp
  contact/contact_law.cpp
  contact/linear.cpp
  contact/hertz_mindlin.cpp
  wall/wall.cpp
)
set_target_properties(porescale_lib PROPERTIES OUTPUT_NAME porescale)
target_include_directories(porescale_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(porescale_lib PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX fmt::fmt)
add_library(porelab::porescale ALIAS porescale_lib)
