# ecovil_scenario_doc --check fails on a docs/scenario-format.md whose tables differ from the field
# list (a changed default, a key without its meaning, a missing table) and --fix regenerates them.
# cmake -DTOOL=<ecovil_scenario_doc> -DDOC=<docs/scenario-format.md> -DWORK=<dir> -P scenario_doc_drift.cmake
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
file(READ ${DOC} doc)

function(expect_check file rc needle)
  execute_process(COMMAND ${TOOL} --check ${file} RESULT_VARIABLE got ERROR_VARIABLE err OUTPUT_QUIET)
  if(NOT got EQUAL ${rc})
    message(FATAL_ERROR "--check ${file}: exit ${got}, expected ${rc}:\n${err}")
  endif()
  if(needle AND NOT err MATCHES "${needle}")
    message(FATAL_ERROR "--check ${file}: no '${needle}' in:\n${err}")
  endif()
endfunction()

expect_check(${DOC} 0 "")

# A default that drifted (step_ms 100 -> 50): named, then --fix restores the field list's value.
string(REPLACE "| `step_ms` | integer | ms | 100 |" "| `step_ms` | integer | ms | 50 |" drifted "${doc}")
if(drifted STREQUAL doc)
  message(FATAL_ERROR "the step_ms row of ${DOC} is not where this test expects it")
endif()
file(WRITE ${WORK}/drifted.md "${drifted}")
expect_check(${WORK}/drifted.md 1 "top: the table differs from the field list")
execute_process(COMMAND ${TOOL} --fix ${WORK}/drifted.md RESULT_VARIABLE rc)
file(READ ${WORK}/drifted.md fixed)
if(NOT rc EQUAL 0 OR NOT fixed STREQUAL doc)
  message(FATAL_ERROR "--fix did not restore the document (exit ${rc})")
endif()

# A key without its meaning.
string(REGEX REPLACE "(\\| `after_stop_m` \\| [^\n]*\\| )[^|\n]+( \\|\n)" "\\1\\2" no_meaning "${doc}")
file(WRITE ${WORK}/no_meaning.md "${no_meaning}")
expect_check(${WORK}/no_meaning.md 1 "road.after_stop_m: no meaning in the table")

# A section without its table.
string(FIND "${doc}" "<!-- scenario-fields: vil -->" vil_at)
string(SUBSTRING "${doc}" 0 ${vil_at} no_vil)
file(WRITE ${WORK}/no_vil.md "${no_vil}")
expect_check(${WORK}/no_vil.md 1 "no table for section 'vil'")
