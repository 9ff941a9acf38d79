# Compiler warnings and sanitizer flags as INTERFACE targets (pbrt-v4 style).
add_library(btf_warnings INTERFACE)
add_library(btf::warnings ALIAS btf_warnings)
target_compile_options(btf_warnings INTERFACE
  $<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wno-sign-conversion -Wnon-virtual-dtor -Woverloaded-virtual>)
if(BTF_WERROR)
  target_compile_options(btf_warnings INTERFACE $<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-Werror>)
endif()

add_library(btf_options INTERFACE)
add_library(btf::options ALIAS btf_options)
if(BTF_SANITIZE)
  target_compile_options(btf_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(btf_options INTERFACE -fsanitize=address,undefined)
endif()
