# libFuzzer targets, one per parser. Only built when configured with clang and
# -DPLACEKB_FUZZ=ON (see scripts/fuzz.sh, which configures build-fuzz itself):
#   cmake -S . -B build-fuzz -DPLACEKB_FUZZ=ON -DPLACEKB_WERROR=OFF \
#         -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo
# The parser libraries get coverage instrumentation and ASan+UBSan here, so the fuzzer
# sees inside them; the targets link libFuzzer's main.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PLACEKB_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
endif()

set(PLACEKB_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
foreach(lib placekb_db placekb_ingest placekb_reasoner)
  target_compile_options(${lib} PRIVATE ${PLACEKB_FUZZ_FLAGS})
endforeach()

foreach(name event_json event_owl rawdata csv)
  add_executable(${name}_fuzz ${name}_fuzz.cpp)
  target_compile_options(${name}_fuzz PRIVATE -fsanitize=fuzzer,address,undefined
    -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name}_fuzz PRIVATE placekb_reasoner placekb_ingest placekb_db)
endforeach()
