# Unit tests of include/lans/analysis: curvature (Sec. 5.3) and the Prop. 2 measurement (Sec. 3.3, App. A.3).
lans_add_test(test_analysis_curvature SOURCES test_curvature.cpp)
lans_add_test(test_analysis_jacobian_penalty SOURCES test_jacobian_penalty.cpp)
