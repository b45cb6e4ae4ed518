# calibrate: parameter spaces, objectives against lab curves, NLopt drivers, the run store, reports.
add_library(calibrate_lib SHARED minimize.cpp lab_data.cpp calibration_file.cpp objective.cpp run_store.cpp gauss_newton.cpp calibration.cpp)
set_target_properties(calibrate_lib PROPERTIES OUTPUT_NAME calibrate)
target_include_directories(calibrate_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(calibrate_lib PUBLIC NLopt::nlopt porelab::common nlohmann_json::nlohmann_json Eigen3::Eigen PRIVATE porelab::upscale_sweep fmt::fmt)
add_library(porelab::calibrate ALIAS calibrate_lib)

add_executable(calibrate_app app/main.cpp)
set_target_properties(calibrate_app PROPERTIES OUTPUT_NAME calibrate)
target_compile_definitions(calibrate_app PRIVATE PORELAB_PLOT_TOOL="${PROJECT_SOURCE_DIR}/tools/plot/porelab_plot.py")
target_link_libraries(calibrate_app PRIVATE calibrate_lib CLI11::CLI11 fmt::fmt)
porelab_light_optimisation(calibrate_lib)
porelab_light_optimisation(calibrate_app)
