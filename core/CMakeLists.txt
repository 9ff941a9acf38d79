# btf_core (btf::core): what the synthesizer and the runtime share. Never links Embree or GL.
# Its objects but the two files that call OpenImageIO (image_file.cpp, package_io.cpp) are
# also btf_core_base, which btf-synth links: it loads those two files' code on first use
# instead (synth/file_io.h). One compile of each file serves both (btf_core_objects).
set(core_io_sources ${CMAKE_CURRENT_SOURCE_DIR}/image_file.cpp
                    ${CMAKE_CURRENT_SOURCE_DIR}/package_io.cpp)
set(BTF_CORE_IO_SOURCES ${core_io_sources} PARENT_SCOPE)
file(GLOB core_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM core_sources ${core_io_sources})
file(GLOB shader_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.glsl)
add_library(btf_core_objects OBJECT ${core_sources} ${shader_sources})
set_source_files_properties(${shader_sources} PROPERTIES HEADER_FILE_ONLY ON)
target_include_directories(btf_core_objects PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(btf_core_objects PUBLIC
  GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL
  BTF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BTF_SHADER_DIR="${PROJECT_SOURCE_DIR}/shaders")
# Imath for half floats (package_storage.cpp) and OpenEXR for the package writer
# (package_write.cpp): a few small libraries, not OpenImageIO's chain.
target_link_libraries(btf_core_objects
  PUBLIC glm::glm nlohmann_json::nlohmann_json Imath::Imath OpenEXR::OpenEXR TBB::tbb
         Threads::Threads
         btf::options
  PRIVATE btf::warnings)

add_library(btf_core_base STATIC)
target_link_libraries(btf_core_base PUBLIC btf_core_objects)

add_library(btf_core STATIC ${core_io_sources})
add_library(btf::core ALIAS btf_core)
target_link_libraries(btf_core PUBLIC btf_core_objects OpenImageIO::OpenImageIO
                      PRIVATE btf::warnings)
