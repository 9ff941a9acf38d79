# Two libraries, so that headless programs never link a window system:
#   btf_runtime (btf::runtime): runtime/*.cpp but *_main.cpp: the EGL context, the GL debug
#     log, shaders, textures, base maps and the renderers (SurfaceRenderers), headless
#     rendering. Used by btf-check, the GL tests and the benchmarks.
#   btf_viewer (btf::viewer): runtime/viewer/*.cpp: the GLFW window, the ImGui panel, the
#     camera controls and the frame loop, on top of btf_runtime.
#   btf-view: the command line (view_main.cpp), headless or windowed.
file(GLOB runtime_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER runtime_sources EXCLUDE REGEX "_main\\.cpp$")
if(NOT runtime_sources)
  return()
endif()
add_library(btf_runtime STATIC ${runtime_sources})
add_library(btf::runtime ALIAS btf_runtime)
target_link_libraries(btf_runtime PUBLIC btf::core btf_glad PkgConfig::EGL PRIVATE btf::warnings)

# The windowed viewer's panel: Debian's libimgui.a, which holds the GLFW and OpenGL3 backends
# too (#include <imgui.h>, <backends/imgui_impl_glfw.h>), and leaves font packing and
# rasterizing to Debian's libstb (libstb-dev, which libimgui-dev depends on).
file(GLOB viewer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/*.cpp)
find_library(STB_LIBRARY stb)
btf_require(STB_LIBRARY "stb" libstb-dev)
add_library(btf_viewer STATIC ${viewer_sources})
add_library(btf::viewer ALIAS btf_viewer)
target_link_libraries(btf_viewer PUBLIC btf::runtime PkgConfig::GLFW3
                      PRIVATE ${IMGUI_LIBRARY} ${STB_LIBRARY} btf::warnings)
target_include_directories(btf_viewer SYSTEM PRIVATE ${IMGUI_INCLUDE_DIR})

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/view_main.cpp)
  add_executable(btf-view view_main.cpp)
  target_link_libraries(btf-view PRIVATE btf::viewer CLI11::CLI11 btf::warnings)
endif()
