foreach(t stream_observer controller log_replay)
  lans_add_test(test_deploy_${t} SOURCES test_${t}.cpp)
endforeach()
