# Google Benchmark programs and sweeps: bench/NAME.cpp builds bench-NAME in build/bin. Those
# named gl_* also link the runtime, btf-check's library and the evaluation library
# (bench/eval, added with the runtime): they render with GL.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source ${bench_sources})
  get_filename_component(stem ${source} NAME_WE)
  add_executable(bench-${stem} ${source})
  target_link_libraries(bench-${stem} PRIVATE btf::synth benchmark::benchmark btf::warnings)
  if(TARGET btf_runtime AND stem MATCHES "^gl_")
    target_link_libraries(bench-${stem} PRIVATE btf::runtime)
    if(TARGET btf_eval)
      target_link_libraries(bench-${stem} PRIVATE btf::eval)
    endif()
  endif()
endforeach()
