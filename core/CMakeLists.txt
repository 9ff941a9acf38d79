# btf_core: what the synthesizer and the runtime share. Never links Embree or GL.
file(GLOB core_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB shader_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.glsl)
add_library(btf_core STATIC ${core_sources} ${shader_sources})
add_library(btf::core ALIAS btf_core)
set_source_files_properties(${shader_sources} PROPERTIES HEADER_FILE_ONLY ON)
target_include_directories(btf_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(btf_core PUBLIC
  GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL
  BTF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BTF_SHADER_DIR="${PROJECT_SOURCE_DIR}/shaders")
target_link_libraries(btf_core
  PUBLIC glm::glm nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO TBB::tbb Threads::Threads
         btf::options
  PRIVATE btf::warnings)
