# libFuzzer targets for the decoders of what arrives over the link (clang only; tests/fuzz/run
# builds them with the whole tree instrumented: -fsanitize=fuzzer-no-link,address,undefined).
foreach(target frame_fuzz package_fuzz)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE bodybooth_wire)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(wire_fuzz_seeds seeds.cpp)
target_link_libraries(wire_fuzz_seeds PRIVATE bodybooth_wire)
