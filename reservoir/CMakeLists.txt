# reservoir: 1-D depletion / compaction / stress-transfer model on SUNDIALS (CVODE), reading tables.
add_library(reservoir_lib SHARED cvode.cpp)
set_target_properties(reservoir_lib PROPERTIES OUTPUT_NAME reservoir)
target_include_directories(reservoir_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(reservoir_lib PUBLIC SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
                      SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared)
add_library(porelab::reservoir ALIAS reservoir_lib)
