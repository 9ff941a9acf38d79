# btf_runtime: GL 4.5 context (EGL headless or GLFW window), textures, renderers, viewer.
file(GLOB runtime_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER runtime_sources EXCLUDE REGEX "_main\\.cpp$")
if(NOT runtime_sources)
  return()
endif()
add_library(btf_runtime STATIC ${runtime_sources})
add_library(btf::runtime ALIAS btf_runtime)
target_link_libraries(btf_runtime PUBLIC btf::core btf_glad PkgConfig::EGL PkgConfig::GLFW3
                      PRIVATE btf::warnings)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/view_main.cpp)
  add_executable(btf-view view_main.cpp)
  target_link_libraries(btf-view PRIVATE btf::runtime CLI11::CLI11 btf::warnings)
endif()

# The windowed viewer's panel (runtime/viewer*.cpp): Debian's libimgui.a, which holds the
# GLFW and OpenGL3 backends too (#include <imgui.h>, <backends/imgui_impl_glfw.h>), and
# leaves font packing and rasterizing to Debian's libstb (libstb-dev, which libimgui-dev
# depends on).
find_library(STB_LIBRARY stb)
btf_require(STB_LIBRARY "stb" libstb-dev)
target_include_directories(btf_runtime SYSTEM PRIVATE ${IMGUI_INCLUDE_DIR})
target_link_libraries(btf_runtime PRIVATE ${IMGUI_LIBRARY} ${STB_LIBRARY})
