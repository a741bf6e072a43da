// A channel of dimension 0 is not a channel.
#include "lans/space/signaled_space.hpp"

int main() { return lans::signaled_space<2, 1>::dim; }
