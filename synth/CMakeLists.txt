# btf_synth (btf::synth): Embree tracing, pyramids, PCA, packing. Must never link GL, GLFW or
# glad. Like btf::core, also a btf_synth_base for btf-synth, without the files that call
# OpenImageIO (raw_io.cpp, import.cpp) and requireFileIo's linked form.
# CLI11 (header-only) for synth/cli.cpp, the command line as a library function; libzip for
# --from-images of a zip (synth/import.cpp; pkg-config, as export/CMakeLists.txt says why).
pkg_check_modules(LIBZIP QUIET IMPORTED_TARGET libzip)
btf_require(LIBZIP_FOUND "libzip" libzip-dev)

set(dir ${CMAKE_CURRENT_SOURCE_DIR})
set(synth_io_sources ${dir}/raw_io.cpp ${dir}/import.cpp)
file(GLOB synth_sources CONFIGURE_DEPENDS ${dir}/*.cpp)
list(FILTER synth_sources EXCLUDE REGEX "_main\\.cpp$")
list(REMOVE_ITEM synth_sources ${synth_io_sources} ${dir}/file_io_linked.cpp
                                ${dir}/file_io_forward.cpp ${dir}/file_io_module.cpp)
add_library(btf_synth_objects OBJECT ${synth_sources})
# Its results are defined lane by lane for every instruction set it picks at run time
# (synth/block_product.h): no fused multiply-adds, which would round differently. GCC 12
# warns falsely inside its own AVX-512 conversion intrinsic (its undefined source register).
set_source_files_properties(${dir}/block_product.cpp PROPERTIES COMPILE_OPTIONS
                            "-ffp-contract=off;-Wno-psabi;-Wno-maybe-uninitialized")
target_link_libraries(btf_synth_objects PUBLIC btf_core_objects embree Eigen3::Eigen btf_spectra
                      PRIVATE CLI11::CLI11 btf::warnings)

add_library(btf_synth_base STATIC)
target_link_libraries(btf_synth_base PUBLIC btf_synth_objects btf_core_base)

add_library(btf_synth STATIC ${synth_io_sources} ${dir}/file_io_linked.cpp)
add_library(btf::synth ALIAS btf_synth)
target_link_libraries(btf_synth PUBLIC btf_synth_objects btf::core
                      PRIVATE PkgConfig::LIBZIP btf::warnings)

# The file I/O module (synth/file_io.h): the four OpenImageIO files again, position
# independent, and the table they are reached through. Its references to the rest of the
# project stay undefined here and bind to btf-synth's exported btf:: symbols when it loads;
# -Bsymbolic-functions keeps its own functions its own, never btf-synth's forwarders.
add_library(btf_file_io MODULE ${BTF_CORE_IO_SOURCES} ${synth_io_sources} ${dir}/file_io_module.cpp)
target_include_directories(btf_file_io PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(btf_file_io PRIVATE
  $<TARGET_PROPERTY:btf_core_objects,INTERFACE_COMPILE_DEFINITIONS>)
target_link_libraries(btf_file_io PRIVATE OpenImageIO::OpenImageIO PkgConfig::LIBZIP TBB::tbb
                      glm::glm nlohmann_json::nlohmann_json Imath::Imath btf::options
                      btf::warnings)
target_link_options(btf_file_io PRIVATE LINKER:-Bsymbolic-functions LINKER:--as-needed)
set_target_properties(btf_file_io PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})

# btf-synth: every object of the two base libraries (the module may call any of them), its
# btf:: symbols exported for the module, and the forwarding definitions of the file functions.
add_executable(btf-synth synth_main.cpp ${dir}/file_io_forward.cpp)
target_link_libraries(btf-synth PRIVATE btf_synth_base btf_core_base ${CMAKE_DL_LIBS}
                      btf::warnings)
set_target_properties(btf-synth PROPERTIES
  LINK_LIBRARY_OVERRIDE_btf_synth_base WHOLE_ARCHIVE
  LINK_LIBRARY_OVERRIDE_btf_core_base WHOLE_ARCHIVE
  LINK_DEPENDS ${dir}/file_io_exports.list)
target_link_options(btf-synth PRIVATE LINKER:--dynamic-list=${dir}/file_io_exports.list)
add_dependencies(btf-synth btf_file_io)
