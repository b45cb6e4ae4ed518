# reservoir: 1-D depletion / compaction / stress-transfer model on SUNDIALS (CVODE), reading tables.
add_library(reservoir_lib SHARED band_lu.cpp cvode.cpp rock.cpp depletion.cpp analytic.cpp verification.cpp geomechanics.cpp field.cpp forecast.cpp)
set_target_properties(reservoir_lib PROPERTIES OUTPUT_NAME reservoir)
target_include_directories(reservoir_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(reservoir_lib PUBLIC porelab::upscale porelab::common SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared
                      SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared
                      SUNDIALS::sunlinsolband_shared SUNDIALS::sunmatrixband_shared nlohmann_json::nlohmann_json
                      PRIVATE fmt::fmt)
add_library(porelab::reservoir ALIAS reservoir_lib)

add_executable(reservoir_app app/main.cpp)
set_target_properties(reservoir_app PROPERTIES OUTPUT_NAME reservoir)
target_include_directories(reservoir_app PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(reservoir_app PRIVATE PORELAB_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
target_link_libraries(reservoir_app PRIVATE reservoir_lib CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
porelab_light_optimisation(reservoir_app)
