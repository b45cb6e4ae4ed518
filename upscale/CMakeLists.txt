# upscale: sweeps of lab tests -> constitutive tables; table schema, interpolation, export.
add_library(upscale_lib SHARED table.cpp table_io.cpp)
set_target_properties(upscale_lib PROPERTIES OUTPUT_NAME upscale)
target_include_directories(upscale_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(upscale_lib PUBLIC porelab::common)
add_library(porelab::upscale ALIAS upscale_lib)
