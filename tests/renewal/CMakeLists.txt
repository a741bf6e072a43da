foreach(t bernoulli periodic always empirical discrete_gamma thinned any_process from_string stationary
          renewal_concepts)
  lans_add_test(test_renewal_${t} SOURCES test_${t}.cpp)
endforeach()
