# Runs `groundeye sim` three times: twice with one seed, once with another, and checks that
# metrics.json's "digest" (a hash of every frame, ground-truth image, sensor reading and
# pose) is identical for the first two and different for the third.
#   cmake -DGROUNDEYE=<exe> -DOUT=<dir> -P same_digest.cmake
function(run_sim dir seed result)
  execute_process(COMMAND ${GROUNDEYE} sim --frames 12 --overlays 0 --seed ${seed} --no-distance -q --out ${dir}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "groundeye sim failed (${rc}):\n${out}${err}")
  endif()
  file(READ ${dir}/metrics.json json)
  string(JSON digest GET "${json}" digest)
  set(${result} ${digest} PARENT_SCOPE)
endfunction()
run_sim(${OUT}/a 5 a)
run_sim(${OUT}/b 5 b)
run_sim(${OUT}/c 6 c)
if(NOT a STREQUAL b)
  message(FATAL_ERROR "one seed, two digests: ${a} and ${b}")
endif()
if(a STREQUAL c)
  message(FATAL_ERROR "seeds 5 and 6 gave the same digest ${a}")
endif()
message(STATUS "ok: digest ${a} reproduced; seed 6 gives ${c}")
