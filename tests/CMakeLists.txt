# One GoogleTest executable per test file, registered with ctest.
#   tests/core/*_test.cpp, tests/synth/*_test.cpp   label unit
#   tests/gl/*_test.cpp                              label gl   (headless EGL on Mesa)
#   tests/e2e/*_test.cpp                             label e2e
#   tests/slurm/*_test.cpp                           label slurm (a one-node cluster; root)
#   tests/export/*_test.cpp                          label unit (btf-export)
# A file named *_slow_test.cpp also gets the label slow.
function(btf_add_tests folder label)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  foreach(source ${test_sources})
    get_filename_component(stem ${source} NAME_WE)
    set(target test_${folder}_${stem})
    add_executable(${target} ${source} ${CMAKE_CURRENT_SOURCE_DIR}/test_util.cpp)
    target_link_libraries(${target} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main btf::warnings)
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${target} PRIVATE
      BTF_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}" BTF_TEST_TMP="${CMAKE_BINARY_DIR}/test-tmp")
    set(labels ${label})
    if(stem MATCHES "_slow_test$")
      list(APPEND labels slow)
    endif()
    gtest_discover_tests(${target} PROPERTIES LABELS "${labels}" DISCOVERY_TIMEOUT 60)
  endforeach()
endfunction()

btf_add_tests(core unit btf::core)
btf_add_tests(synth unit btf::synth)
btf_add_tests(slurm slurm btf::synth)
# tests/export: the btf-export library (label unit); export_cli_test.cpp runs the binary.
btf_add_tests(export unit btf::export)
if(TARGET test_export_export_cli_test)
  add_dependencies(test_export_export_cli_test btf-export)
endif()
if(TARGET btf_runtime)
  btf_add_tests(gl gl btf::runtime)
  # viewer_test.cpp and view_cli_test.cpp run the btf-view binary (window and headless)
  foreach(test test_gl_viewer_test test_gl_view_cli_test)
    if(TARGET ${test} AND TARGET btf-view)
      add_dependencies(${test} btf-view)
    endif()
  endforeach()
  btf_add_tests(e2e e2e btf::synth btf::runtime)
  # Stand-ins for file_io_module_test.cpp: a module "from another build" (an entry with a
  # foreign ABI) and a shared object without the entry.
  foreach(fake stale foreign)
    add_library(${fake}_file_io MODULE ${CMAKE_CURRENT_SOURCE_DIR}/e2e/fake_file_io_module.cpp)
    target_include_directories(${fake}_file_io PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(${fake}_file_io PRIVATE
      $<TARGET_PROPERTY:btf_core_objects,INTERFACE_COMPILE_DEFINITIONS>
      $<$<STREQUAL:${fake},foreign>:BTF_FAKE_WITHOUT_ENTRY>)
    target_link_libraries(${fake}_file_io PRIVATE glm::glm nlohmann_json::nlohmann_json
                          Imath::Imath btf::warnings)
    set_target_properties(${fake}_file_io PROPERTIES
                          LIBRARY_OUTPUT_DIRECTORY ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
    add_dependencies(test_e2e_file_io_module_test ${fake}_file_io)
  endforeach()
  add_dependencies(test_e2e_file_io_module_test btf-synth btf_file_io)
endif()

# btf-synth must run on servers without GL: none of its own dependencies may be GL, EGL or
# GLFW (Debian's OpenImageIO reaches libGLX through OpenCV, which is not ours to drop).
add_test(NAME Build.SynthLinksNoGl
         COMMAND sh -c "readelf -d \"$<TARGET_FILE:btf-synth>\" | grep NEEDED | grep -iE 'libGL|libEGL|glfw|libOpenGL' && exit 1 || exit 0")
set_tests_properties(Build.SynthLinksNoGl PROPERTIES LABELS unit)

# btf-synth loads OpenImageIO (and libzip) only through its file I/O module, on first use
# (synth/file_io.h): neither is among its own dependencies (it writes packages with OpenEXR's
# library), and the module is built beside it.
add_test(NAME Build.SynthLinksNoOpenImageIO
         COMMAND sh -c "test -f \"$2\" && readelf -d \"$1\" | grep NEEDED | grep -q libOpenEXR && ! readelf -d \"$1\" | grep NEEDED | grep -iE 'OpenImageIO|libzip'"
                 sh $<TARGET_FILE:btf-synth> $<TARGET_FILE:btf_file_io>)
set_tests_properties(Build.SynthLinksNoOpenImageIO PROPERTIES LABELS unit)

# btf-export links the synthesizer's library and libzip, no GL either.
add_test(NAME Build.ExportLinksNoGl
         COMMAND sh -c "readelf -d \"$<TARGET_FILE:btf-export>\" | grep NEEDED | grep -iE 'libGL|libEGL|glfw|libOpenGL' && exit 1 || exit 0")
set_tests_properties(Build.ExportLinksNoGl PROPERTIES LABELS unit)

# btf-check is headless: it links the runtime library, never the viewer's GLFW or ImGui. GLFW
# is a shared library (readelf NEEDED); Debian's ImGui is static, so its symbols are looked
# for in the binary, after making sure the binary has symbols to look through.
if(TARGET btf-check)
  add_test(NAME Build.CheckLinksNoWindow
           COMMAND sh -c "! readelf -d \"$1\" | grep NEEDED | grep -i glfw && nm -C \"$1\" | grep -q 'btf::runCheck' && ! nm -C \"$1\" | grep -E ' (ImGui::|ImGui_Impl|glfw)' | head -5 | grep ."
                   sh $<TARGET_FILE:btf-check>)
  set_tests_properties(Build.CheckLinksNoWindow PROPERTIES LABELS unit)
endif()

# The evaluation report's quick mode (scripts/report/report.py --small): every section runs
# its sweep at tiny sizes and the page is checked (every picture it shows is a PNG, no table
# holds nan or inf), so the report command cannot rot. Its sweeps run the benchmark programs,
# so it is registered only where they are built (not in the sanitizer build).
find_program(BTF_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(BTF_GNUPLOT gnuplot)
if(TARGET btf_runtime AND BTF_BUILD_BENCH AND BTF_PYTHON3 AND BTF_GNUPLOT)
  add_test(NAME Report.SmallModeRuns
           COMMAND ${BTF_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/report/report.py --small --threads 1
                   --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
                   --out ${CMAKE_BINARY_DIR}/test-tmp/report/out
                   --results ${CMAKE_BINARY_DIR}/test-tmp/report/results)
  set_tests_properties(Report.SmallModeRuns PROPERTIES LABELS e2e TIMEOUT 300)
elseif(TARGET btf_runtime AND BTF_BUILD_BENCH)
  message(WARNING "python3 or gnuplot missing: the report test is not registered (scripts/setup.sh installs them)")
endif()
