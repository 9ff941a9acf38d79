# libFuzzer harnesses: a project of their own, configured by scripts/fuzz.sh with clang (the
# fuzzer runtime comes with clang's compiler-rt), so the main build never needs clang. Every
# file here, btf_core and the raw BTF reader are instrumented (-fsanitize=fuzzer-no-link with
# AddressSanitizer and UndefinedBehaviorSanitizer).
cmake_minimum_required(VERSION 3.25)
project(btf_fuzz LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
get_filename_component(btf_root ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
# core/CMakeLists.txt names its include folder and shader folder by PROJECT_SOURCE_DIR.
set(PROJECT_SOURCE_DIR ${btf_root})

set(BTF_BUILD_RUNTIME OFF)
set(BTF_BUILD_TESTS OFF)
set(BTF_BUILD_BENCH OFF)
set(BTF_SANITIZE OFF)
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                    -fno-sanitize-recover=undefined -g)
add_link_options(-fsanitize=address,undefined)
include(${btf_root}/cmake/Warnings.cmake)
include(${btf_root}/cmake/Dependencies.cmake)
add_subdirectory(${btf_root}/core core)

# The raw BTF reader without the rest of btf_synth (no Embree needed), and the huge-page
# allocation its RawBtf uses.
add_library(fuzz_raw_io STATIC ${btf_root}/synth/raw_io.cpp ${btf_root}/synth/huge_pages.cpp)
target_link_libraries(fuzz_raw_io PUBLIC btf::core)
# The image-set name parser and the Bonn reader and writer, likewise without their libraries.
target_sources(fuzz_raw_io PRIVATE ${btf_root}/synth/import_names.cpp
                                   ${btf_root}/export/bonn_read.cpp ${btf_root}/export/bonn_write.cpp)

# Writes the Bonn seeds with the project's own writer: make_bonn_seed FOLDER.
add_executable(make_bonn_seed make_bonn_seed.cpp)
target_link_libraries(make_bonn_seed PRIVATE fuzz_raw_io)
# Writes the small raw and partial raw seeds: make_raw_seed RAW_FOLDER RAW_PART_FOLDER.
add_executable(make_raw_seed make_raw_seed.cpp)
target_link_libraries(make_raw_seed PRIVATE fuzz_raw_io)
# Writes the environment-map seeds: make_environment_seed FOLDER.
add_executable(make_environment_seed make_environment_seed.cpp)
target_link_libraries(make_environment_seed PRIVATE fuzz_raw_io)

foreach(target scene package raw raw_part image_name bonn environment)
  add_executable(fuzz-${target} fuzz_${target}.cpp)
  target_include_directories(fuzz-${target} PRIVATE ${btf_root}/tests)
  target_link_libraries(fuzz-${target} PRIVATE fuzz_raw_io)
  target_link_options(fuzz-${target} PRIVATE -fsanitize=fuzzer)
endforeach()
