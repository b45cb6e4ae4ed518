# calibrate: parameter spaces, objectives against lab curves, NLopt drivers.
add_library(calibrate_lib SHARED minimize.cpp)
set_target_properties(calibrate_lib PROPERTIES OUTPUT_NAME calibrate)
target_include_directories(calibrate_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(calibrate_lib PUBLIC NLopt::nlopt)
add_library(porelab::calibrate ALIAS calibrate_lib)
