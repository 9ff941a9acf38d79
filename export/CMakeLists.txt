# btf_export (btf::export): image-set and Bonn .btf writers, the Bonn reader, runExport();
# btf-export: the command line. Never links GL.
# pkg-config: Debian 12's libzip CMake package names tools (zipcmp) that libzip-dev lacks.
pkg_check_modules(LIBZIP QUIET IMPORTED_TARGET libzip)
btf_require(LIBZIP_FOUND "libzip" libzip-dev)

file(GLOB export_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER export_sources EXCLUDE REGEX "_main\\.cpp$")
add_library(btf_export STATIC ${export_sources})
add_library(btf::export ALIAS btf_export)
target_link_libraries(btf_export PUBLIC btf::synth PRIVATE PkgConfig::LIBZIP CLI11::CLI11 btf::warnings)

add_executable(btf-export export_main.cpp)
target_link_libraries(btf-export PRIVATE btf::export btf::warnings)
