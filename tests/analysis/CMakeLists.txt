# Unit tests of include/lans/analysis: the finite-difference core and the actor as a function of its
# input, curvature (Sec. 5.3), the Prop. 2 measurement (Sec. 3.3, App. A.3) and recording it on an AMDP.
foreach(t finite_difference policy_eval curvature jacobian_penalty async_input)
  lans_add_test(test_analysis_${t} SOURCES test_${t}.cpp)
endforeach()
