# common: the leaf library every stage links (nothing here knows about any stage): quantities with
# units, validated TOML input, the HDF5 wrapper, the shared error type, output directories, time
# series, input files, Ctrl-C.
add_library(common_lib SHARED porelab/units.cpp porelab/toml_reader.cpp porelab/key_catalogue.cpp porelab/h5.cpp porelab/resources.cpp porelab/sha256.cpp porelab/output_dir.cpp porelab/text_file.cpp porelab/interrupt.cpp porelab/series.cpp)
set_target_properties(common_lib PROPERTIES OUTPUT_NAME porelab_common)
target_include_directories(common_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(common_lib PUBLIC Eigen3::Eigen HDF5::HDF5 toml11::toml11 PRIVATE fmt::fmt OpenSSL::Crypto)
add_library(porelab::common ALIAS common_lib)
porelab_light_optimisation(common_lib)
