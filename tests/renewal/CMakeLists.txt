foreach(t bernoulli periodic always empirical discrete_gamma thinned any_process from_string stationary
          renewal_concepts law verify fit)
  lans_add_test(test_renewal_${t} SOURCES test_${t}.cpp)
endforeach()

# The static_assert of law<D> for a description without pmf or hazard (files in tests/compile_fail/).
lans_add_compile_test(cf_renewal_law_ok ../compile_fail/renewal_law_ok.cpp OK)
lans_add_compile_test(cf_renewal_law_ko ../compile_fail/renewal_law_ko.cpp KO
  REGEX "D must define `double pmf\\(int k\\) const`")
