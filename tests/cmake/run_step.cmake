# Shared by the ctest drivers run with `cmake -P` (cmake_consume, serial_build): run_step(name cmd...) runs
# one command, echoing it under the driver's tag (set RUN_STEP_TAG before including), and stops the driver
# with the command's exit code in the message if it fails.
function(run_step name)
  list(JOIN ARGN " " pretty)
  message(STATUS "[${RUN_STEP_TAG}] ${name}: ${pretty}")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "[${RUN_STEP_TAG}] ${name} failed (exit ${rc})")
  endif()
endfunction()
