# ctest template.regenerates: the generator makes templates/face68.json again from ICT-FaceKit
# byte for byte (skipped, and passing, where ../shared/data is absent).
#   cmake -DGENERATOR=exe -DICT=dir -DEXPECTED=face68.json -DOUTPUT=tmp.json -P this
if(NOT EXISTS "${ICT}/generic_neutral_mesh.obj")
  message("skipped: ${ICT} is not here")
  return()
endif()
execute_process(COMMAND "${GENERATOR}" "${ICT}" "${OUTPUT}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the generator failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${OUTPUT}" "${EXPECTED}" RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  message(FATAL_ERROR "${OUTPUT} differs from ${EXPECTED}: regenerate and commit it")
endif()
