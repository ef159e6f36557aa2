# cmake -DCOMMAND=PROGRAM;ARG... -DOUTPUT=FILE -P WriteCommandOutput.cmake: the program's
# standard output as FILE, written whole or not at all (a build step that makes a file).
execute_process(COMMAND ${COMMAND} OUTPUT_FILE ${OUTPUT}.part RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  file(REMOVE ${OUTPUT}.part)
  message(FATAL_ERROR "${COMMAND}: exit ${status}")
endif()
file(RENAME ${OUTPUT}.part ${OUTPUT})
