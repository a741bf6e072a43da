// Must not compile: a GRU with zero units.
#include "lans/nn/backbone.hpp"

struct bad_spec : lans::nn::backbone_spec {
  static constexpr int gru_hidden = 0;
};

int main() { lans::nn::backbone<float, bad_spec> net(3, 2); }
