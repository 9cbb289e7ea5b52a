# cmake -DPBDWOOD=... [-DFEM_REFERENCE=...] -DPVBATCH=... -DSCENE=... -DCHECK=... -DOUT=...
#       -P run_and_check.cmake
# Runs SCENE shortened (end_time_s 0.05 s and the Voronoi fracture mesh for pbdwood, which also
# preps it; Q1 in 2 load steps for fem_reference) and reads the outputs with ParaView's Python.
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "${what}:\n${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc})")
  endif()
endfunction()

if(NOT PVBATCH)
  message(FATAL_ERROR "ParaView's Python (pvbatch or pvpython) was not found when configuring: "
                      "install python3-paraview (scripts/setup.sh does) and configure again")
endif()
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
file(READ ${SCENE} scene)
string(JSON scene SET "${scene}" end_time_s 0.05)
string(JSON scene SET "${scene}" fem "{\"degree\": 1, \"load_steps\": 2}")
string(JSON scene SET "${scene}" pbd voronoi_mesh true)
file(WRITE ${OUT}/scene.json "${scene}")

run("pbdwood prep" ${PBDWOOD} prep ${OUT}/scene.json --out ${OUT}/prep --quiet)
run("pbdwood run" ${PBDWOOD} run ${OUT}/scene.json --out ${OUT}/pbd --quiet)
set(fem_args)
if(FEM_REFERENCE)
  run("fem_reference run" mpirun --allow-run-as-root --oversubscribe -np 2 ${FEM_REFERENCE} run
      ${OUT}/scene.json --out ${OUT}/fem --quiet)
  set(fem_args --fem ${OUT}/fem)
endif()
run("${PVBATCH} check_outputs.py" ${PVBATCH} ${CHECK} --scene ${OUT}/scene.json --pbd ${OUT}/pbd
    --prep ${OUT}/prep ${fem_args})
