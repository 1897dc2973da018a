# Regression tests of the fuzzers (tests/fuzz): every harness is also built with the normal
# compiler, without libFuzzer, and replays the inputs a fuzzer once failed on, kept in
# tests/fuzz/regressions/<harness>/ (small files found by scripts/fuzz.sh, nothing from
# ../shared). A new finding: copy the minimised crash-/timeout-/oom- file there under a name that
# says what it breaks, fix the reader, and this test keeps it fixed.
set(fuzz_dir ${CMAKE_CURRENT_SOURCE_DIR}/..)
function(fuzz_replay name)
  add_executable(${name}_replay replay_main.cpp ${fuzz_dir}/${name}.cpp)
  target_link_libraries(${name}_replay PRIVATE ${ARGN})
  add_test(NAME ${name}_regressions COMMAND ${name}_replay ${fuzz_dir}/regressions/${name})
  set_tests_properties(${name}_regressions PROPERTIES TIMEOUT 120
    ENVIRONMENT "OPENIMAGEIO_DEBUG=0")
endfunction()
fuzz_replay(fuzz_face_model facerelight_decompose)
fuzz_replay(fuzz_aov_exr facerelight_core)
fuzz_replay(fuzz_scene_json facerelight_core)
fuzz_replay(fuzz_pts facerelight_decompose)
