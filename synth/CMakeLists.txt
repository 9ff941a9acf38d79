# btf_synth: Embree tracing, pyramids, PCA, packing. Must never link GL, GLFW or glad.
file(GLOB synth_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER synth_sources EXCLUDE REGEX "_main\\.cpp$")
add_library(btf_synth STATIC ${synth_sources})
add_library(btf::synth ALIAS btf_synth)
# CLI11 (header-only) for synth/cli.cpp, the command line as a library function; libzip for
# --from-images of a zip (synth/import.cpp; pkg-config, as export/CMakeLists.txt says why).
pkg_check_modules(LIBZIP QUIET IMPORTED_TARGET libzip)
btf_require(LIBZIP_FOUND "libzip" libzip-dev)
target_link_libraries(btf_synth PUBLIC btf::core embree Eigen3::Eigen btf_spectra
                      PRIVATE CLI11::CLI11 PkgConfig::LIBZIP btf::warnings)

add_executable(btf-synth synth_main.cpp)
target_link_libraries(btf-synth PRIVATE btf::synth btf::warnings)
