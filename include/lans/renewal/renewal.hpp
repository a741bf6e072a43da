/// @file renewal.hpp
/// @brief All renewal processes of lans (Def. 2, App. A.1).
#pragma once

#include "lans/renewal/always.hpp"
#include "lans/renewal/any_process.hpp"
#include "lans/renewal/bernoulli.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "lans/renewal/empirical.hpp"
#include "lans/renewal/fit.hpp"
#include "lans/renewal/from_string.hpp"
#include "lans/renewal/law.hpp"
#include "lans/renewal/periodic.hpp"
#include "lans/renewal/renewal_concepts.hpp"
#include "lans/renewal/stationary.hpp"
#include "lans/renewal/thinned.hpp"
#include "lans/renewal/verify.hpp"
