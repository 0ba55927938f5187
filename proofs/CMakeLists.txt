# The lemmas of THEOREM.md as z3 queries: one test per smt/*.smt2, checked by
# check_smt.sh (unsat for lemmas, sat with a model for *_negative_* controls).
find_program(Z3_EXECUTABLE z3 REQUIRED)

set(_proofs_timeout 60)
file(GLOB _proofs_queries CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/smt/*.smt2)
foreach(_query IN LISTS _proofs_queries)
  get_filename_component(_stem ${_query} NAME_WLE)
  add_test(NAME proofs.${_stem}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_smt.sh --timeout ${_proofs_timeout} ${Z3_EXECUTABLE}
                   ${_query})
  set_tests_properties(proofs.${_stem} PROPERTIES TIMEOUT 180 LABELS proofs)
endforeach()

add_test(NAME proofs.checker_mutation COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_checker.sh ${Z3_EXECUTABLE}
                                              ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(proofs.checker_mutation PROPERTIES TIMEOUT 300 LABELS proofs)

add_test(NAME proofs.smt_generated COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gen_smt.py --check)
set_tests_properties(proofs.smt_generated PROPERTIES LABELS proofs)
