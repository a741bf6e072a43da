# Neural core benchmarks. Numbers in the README need -DLANS_NATIVE=ON -DLANS_OPENMP=ON.
lans_add_benchmark(bench_nn SOURCES bench_nn.cpp)
