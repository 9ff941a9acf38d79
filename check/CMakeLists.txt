# btf-check and reports that need both the synthesizer and the runtime.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/check_main.cpp AND TARGET btf_runtime)
  file(GLOB check_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_executable(btf-check ${check_sources})
  target_link_libraries(btf-check PRIVATE btf::synth btf::runtime CLI11::CLI11 btf::warnings)
endif()
