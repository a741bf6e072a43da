foreach(t sensor_log channel_feeds)
  lans_add_test(test_logs_${t} SOURCES test_${t}.cpp)
endforeach()
