# Sanitizer and fuzzing builds (docs/reliability.md). Included by the top-level CMakeLists.txt
# before any target is defined, so that the flags reach the library, the tests and the tools
# alike. UBSan's `undefined` group omits float-cast-overflow (a double too large for an int is
# undefined behaviour and was the cause of real defects here), so it is named explicitly; GCC
# and clang both support it. Every finding aborts (-fno-sanitize-recover), so a test fails.
option(UAVPLAN_SANITIZE "Build everything with AddressSanitizer + UBSan (incl. float-cast-overflow)" OFF)
option(UAVPLAN_BUILD_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; implies the sanitizers)" OFF)

if(UAVPLAN_SANITIZE OR UAVPLAN_BUILD_FUZZ)
  set(UAVPLAN_SANITIZER_FLAGS -fsanitize=address,undefined,float-cast-overflow
                              -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_options(${UAVPLAN_SANITIZER_FLAGS})
  add_link_options(${UAVPLAN_SANITIZER_FLAGS})
endif()

if(UAVPLAN_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "UAVPLAN_BUILD_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage instrumentation everywhere; only the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
