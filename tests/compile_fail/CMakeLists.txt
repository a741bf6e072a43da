# Misuse that must not compile, in Eigen's _ok/_ko style: each _ko has an _ok twin that differs only
# in the misuse (so the _ko fails for that reason alone), and the _ko must fail with the library's
# own diagnostic.
lans_add_compile_test(cf_per_channel_count_ok per_channel_count_ok.cpp OK)
lans_add_compile_test(cf_per_channel_count_ko per_channel_count_ko.cpp KO
  REGEX "per_channel must list exactly one renewal process per channel")
lans_add_compile_test(cf_space_zero_dim_ok space_zero_dim_ok.cpp OK)
lans_add_compile_test(cf_space_zero_dim_ko space_zero_dim_ko.cpp KO REGEX "every channel dimension must be positive")
lans_add_compile_test(cf_channel_index_ok channel_index_ok.cpp OK)
lans_add_compile_test(cf_channel_index_ko channel_index_ko.cpp KO REGEX "channel index out of range")
lans_add_compile_test(cf_channel_vector_dim_ok channel_vector_dim_ok.cpp OK)
lans_add_compile_test(cf_channel_vector_dim_ko channel_vector_dim_ko.cpp KO
  REGEX "vector dimension does not match the space")
lans_add_compile_test(cf_not_an_environment_ok not_an_environment_ok.cpp OK)
lans_add_compile_test(cf_not_an_environment_ko not_an_environment_ko.cpp KO REGEX "constraints not satisfied|Environment")
lans_add_compile_test(cf_not_a_renewal_ok not_a_renewal_ok.cpp OK)
lans_add_compile_test(cf_not_a_renewal_ko not_a_renewal_ko.cpp KO REGEX "ChannelRenewals|RenewalProcess")
lans_add_compile_test(cf_trainer_spec_ok trainer_spec_ok.cpp OK)
lans_add_compile_test(cf_trainer_spec_ko trainer_spec_ko.cpp KO REGEX "does not carry this trainer's Spec")
lans_add_compile_test(cf_task_registry_names_ok task_registry_names_ok.cpp OK)
lans_add_compile_test(cf_task_registry_names_ko task_registry_names_ko.cpp KO
  REGEX "every task needs a name of its own")
lans_add_compile_test(cf_channel_of_name_ok channel_of_name_ok.cpp OK)
lans_add_compile_test(cf_channel_of_name_ko channel_of_name_ko.cpp KO REGEX "unknown_channel")
