# Every dependency comes from Debian 12. A missing one stops configuration with the
# name of the package that provides it (scripts/setup.sh installs them all).
include(FindPkgConfig)

macro(btf_require found what package)
  if(NOT ${found})
    message(FATAL_ERROR "${what} not found: install the Debian package '${package}' "
                        "(scripts/setup.sh installs every dependency)")
  endif()
endmacro()

find_package(Threads REQUIRED)

find_package(embree 3 QUIET CONFIG)
btf_require(embree_FOUND "Embree 3" libembree-dev)

find_package(TBB QUIET CONFIG)
btf_require(TBB_FOUND "oneTBB" libtbb-dev)

find_package(OpenImageIO QUIET CONFIG)
btf_require(OpenImageIO_FOUND "OpenImageIO" libopenimageio-dev)
# Debian 12's OpenImageIO target names /usr/include/opencv4 (from libopencv-dev, which we do
# not need); drop include folders that do not exist instead of pulling OpenCV in.
get_target_property(oiio_includes OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
set(oiio_existing_includes)
foreach(dir ${oiio_includes})
  if(EXISTS "${dir}")
    list(APPEND oiio_existing_includes "${dir}")
  endif()
endforeach()
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES
                      INTERFACE_INCLUDE_DIRECTORIES "${oiio_existing_includes}")

# Imath (half floats) and OpenEXR (the package writer) on their own for btf_core_base, which
# must not pull OpenImageIO in.
find_package(Imath 3 QUIET CONFIG)
btf_require(Imath_FOUND "Imath" libimath-dev)
find_package(OpenEXR 3 QUIET CONFIG)
btf_require(OpenEXR_FOUND "OpenEXR" libopenexr-dev)

find_package(Eigen3 3.3 QUIET NO_MODULE)
btf_require(Eigen3_FOUND "Eigen 3" libeigen3-dev)

find_path(SPECTRA_INCLUDE_DIR Spectra/SymEigsSolver.h)
btf_require(SPECTRA_INCLUDE_DIR "Spectra" libspectra-dev)
add_library(btf_spectra INTERFACE)
target_include_directories(btf_spectra SYSTEM INTERFACE ${SPECTRA_INCLUDE_DIR})
target_link_libraries(btf_spectra INTERFACE Eigen3::Eigen)

find_package(glm QUIET CONFIG)
btf_require(glm_FOUND "GLM" libglm-dev)

find_package(CLI11 QUIET CONFIG)
btf_require(CLI11_FOUND "CLI11" libcli11-dev)

find_package(nlohmann_json 3 QUIET CONFIG)
btf_require(nlohmann_json_FOUND "nlohmann-json" nlohmann-json3-dev)

if(BTF_BUILD_RUNTIME)
  pkg_check_modules(GLFW3 QUIET IMPORTED_TARGET glfw3)
  btf_require(GLFW3_FOUND "GLFW 3" libglfw3-dev)

  pkg_check_modules(EGL QUIET IMPORTED_TARGET egl)
  btf_require(EGL_FOUND "EGL" libegl-dev)

  find_path(IMGUI_INCLUDE_DIR imgui.h PATH_SUFFIXES imgui)
  find_library(IMGUI_LIBRARY imgui)
  btf_require(IMGUI_INCLUDE_DIR "Dear ImGui" libimgui-dev)
  btf_require(IMGUI_LIBRARY "Dear ImGui" libimgui-dev)

  # glad: GL 4.5 core + EGL 1.5 loaders generated at configure time. --reproducible keeps
  # glad off the network; /usr/bin/glad because another Python may come first on PATH.
  find_program(GLAD_EXECUTABLE glad PATHS /usr/bin NO_DEFAULT_PATH)
  btf_require(GLAD_EXECUTABLE "glad" python3-glad)
  set(GLAD_OUT ${CMAKE_BINARY_DIR}/glad)
  if(NOT EXISTS ${GLAD_OUT}/src/gl.c OR NOT EXISTS ${GLAD_OUT}/src/egl.c)
    execute_process(
      COMMAND ${GLAD_EXECUTABLE} --reproducible --quiet --api gl:core=4.5,egl=1.5
              --out-path ${GLAD_OUT} c --loader
      RESULT_VARIABLE glad_result OUTPUT_VARIABLE glad_output ERROR_VARIABLE glad_output)
    if(NOT glad_result EQUAL 0)
      message(FATAL_ERROR "glad failed to generate the GL/EGL loaders:\n${glad_output}")
    endif()
  endif()
  add_library(btf_glad STATIC ${GLAD_OUT}/src/gl.c ${GLAD_OUT}/src/egl.c)
  target_include_directories(btf_glad SYSTEM PUBLIC ${GLAD_OUT}/include)
  target_link_libraries(btf_glad PUBLIC ${CMAKE_DL_LIBS})
  set_target_properties(btf_glad PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()

if(BTF_BUILD_TESTS)
  find_package(GTest QUIET)
  btf_require(GTest_FOUND "GoogleTest" libgtest-dev)
  include(GoogleTest)
endif()
if(BTF_BUILD_BENCH)
  find_package(benchmark QUIET CONFIG)
  btf_require(benchmark_FOUND "Google Benchmark" libbenchmark-dev)
endif()
