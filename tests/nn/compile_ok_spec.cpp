// Must compile: a spec overriding one size by inheritance.
#include "lans/nn/backbone.hpp"

struct my_spec : lans::nn::backbone_spec {
  static constexpr int gru_hidden = 64;
};

int main() { lans::nn::backbone<float, my_spec> net(3, 2); }
