# reservoir: 1-D depletion / compaction / stress-transfer model on SUNDIALS (CVODE), reading tables.
add_library(reservoir_lib SHARED cvode.cpp rock.cpp depletion.cpp analytic.cpp verification.cpp)
set_target_properties(reservoir_lib PROPERTIES OUTPUT_NAME reservoir)
target_include_directories(reservoir_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(reservoir_lib PUBLIC porelab::upscale porelab::common SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
                      SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared
                      SUNDIALS::sunlinsolband_shared SUNDIALS::sunmatrixband_shared)
add_library(porelab::reservoir ALIAS reservoir_lib)
