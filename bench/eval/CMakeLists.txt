# btf_eval (btf::eval): the evaluation's comparisons that a benchmark and its tests share,
# here the filtering correctness of bench-gl_filtering (filtering.h). GL and Embree both, no
# window; added with the runtime, whether or not the benchmarks are built, so that
# tests/e2e/filtering_test.cpp always has it.
file(GLOB eval_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(btf_eval STATIC ${eval_sources})
add_library(btf::eval ALIAS btf_eval)
target_link_libraries(btf_eval PUBLIC btf::check PRIVATE btf::warnings)

# tests/ is added after this folder: link its filtering test once everything is configured.
function(btf_link_eval_test)
  if(TARGET test_e2e_filtering_test)
    target_link_libraries(test_e2e_filtering_test PRIVATE btf::eval)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL btf_link_eval_test)
