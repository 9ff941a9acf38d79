# btf-check: GL relief mapping against the Embree tracer (needs both the synthesizer and the
# headless runtime, never the window).
#   btf_check (btf::check): check/*.cpp but check_main.cpp, runCheck() for tests
#   btf-check: the command line (check_main.cpp)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/check_main.cpp AND TARGET btf_runtime)
  file(GLOB check_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  list(FILTER check_sources EXCLUDE REGEX "_main\\.cpp$")
  add_library(btf_check STATIC ${check_sources})
  add_library(btf::check ALIAS btf_check)
  target_link_libraries(btf_check PUBLIC btf::synth btf::runtime PRIVATE btf::warnings)

  add_executable(btf-check check_main.cpp)
  target_link_libraries(btf-check PRIVATE btf::check CLI11::CLI11 btf::warnings)

  # tests/e2e/check_test.cpp, curved_check_test.cpp, environment_check_test.cpp and
  # compact_check_test.cpp call
  # runCheck() and run the binaries; tests/ is added after this folder, so link them once the
  # whole project is configured.
  function(btf_link_check_test)
    if(TARGET test_e2e_environment_check_test)
      add_dependencies(test_e2e_environment_check_test btf-synth)
    endif()
    foreach(test test_e2e_check_test test_e2e_curved_check_test test_e2e_environment_check_test
                 test_e2e_compact_check_test)
      if(TARGET ${test})
        target_link_libraries(${test} PRIVATE btf::check)
        add_dependencies(${test} btf-check)
      endif()
    endforeach()
  endfunction()
  cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL btf_link_check_test)
endif()
