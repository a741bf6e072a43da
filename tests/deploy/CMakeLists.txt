foreach(t stream_observer controller)
  lans_add_test(test_deploy_${t} SOURCES test_${t}.cpp)
endforeach()
